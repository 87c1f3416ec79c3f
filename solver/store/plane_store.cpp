// The plane store's files: one file of plane records per array (each record padded to 4 KiB),
// read and written with O_DIRECT (no page cache) through a bounce buffer per I/O thread.
#include "solver/store/plane_store.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>

namespace ff {
namespace fs = std::filesystem;

namespace {

constexpr std::size_t page = 4096;

unsigned char* alloc_zeroed(std::size_t bytes) {
  void* p = nullptr;
  if (posix_memalign(&p, page, std::max<std::size_t>(bytes, page)) != 0) throw std::bad_alloc();
  std::memset(p, 0, bytes);
  return static_cast<unsigned char*>(p);
}

std::string why(int err) { return err == ENOSPC ? "no space left on device" : std::strerror(err); }

}  // namespace

plane_store::plane_store(const store_options& o)
    : files_(o.files), ring_(o.ring), keep_(o.keep), dir_(o.dir) {
  if (!files_) return;
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_))
    throw output_error("cannot create the plane store directory '" + dir_.string() +
                       "': " + (ec ? ec.message() : std::string("not a directory")));
  for (int t = 0; t < 2; ++t)  // two readers and two writers: two transfers each way in flight
    io_.emplace_back([this] { worker(true); }), io_.emplace_back([this] { worker(false); });
}

plane_store::~plane_store() {
  {
    std::lock_guard<std::mutex> lk(m_);
    stop_ = true;
  }
  cv_.notify_all();
  for (auto& t : io_) t.join();
  for (auto& r : arrays_) {
    if (r.fd >= 0) {
      ::close(r.fd);
      if (!keep_) {
        std::error_code ec;
        fs::remove(dir_ / r.name, ec);
      }
    }
    std::free(r.mem);
  }
  for (auto* p : pool_) std::free(p);
}

int plane_store::add(const std::string& name, std::size_t bytes, std::size_t stride, int planes) {
  arrays_.emplace_back();  // owned from here on: freed and removed by the destructor
  array& r = arrays_.back();
  r.name = files_ ? "fiberflow-" + std::to_string(::getpid()) + "-" + name + ".planes" : name;
  r.bytes = bytes, r.stride = stride, r.planes = planes;
  r.record = (bytes + page - 1) / page * page;
  r.mem = alloc_zeroed((files_ ? std::size_t(ring_) : std::size_t(planes)) * stride);
  if (files_) {
    const std::string path = (dir_ / r.name).string();
    r.fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_DIRECT, 0644);
    if (r.fd < 0 && errno == EINVAL) {  // no O_DIRECT here (tmpfs): the page cache, dropped
      direct_ = false;
      r.fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC, 0644);
    }
    if (r.fd < 0)
      throw output_error("cannot create the plane store file '" + path + "': " + why(errno));
    const off_t size = off_t(r.record) * planes;
    if (const int err = posix_fallocate(r.fd, 0, size))
      throw output_error(why(err) + " while making the plane store file '" + path + "' (" +
                         std::to_string((size + 1023) >> 10) + " KiB)");
    r.slots.resize(ring_);
    if (pool_.empty() || r.record > pool_record_) {  // 8 buffers of the largest record
      for (auto* p : pool_) std::free(p);
      pool_.assign(8, nullptr), free_.clear();
      for (int b = 0; b < 8; ++b) pool_[b] = alloc_zeroed(r.record), free_.push_back(b);
      pool_record_ = r.record;
    }
  }
  return int(arrays_.size()) - 1;
}

std::size_t plane_store::memory_bytes() const {
  std::size_t b = pool_.size() * pool_record_;
  for (const auto& r : arrays_)
    b += (files_ ? std::size_t(ring_) : std::size_t(r.planes)) * r.stride;
  return b;
}

void plane_store::check() {
  if (!error_.empty() && !defer_) throw output_error(error_);
}

// Waits until slot s of array a is neither being read into nor copied out.
void plane_store::wait_slot(std::unique_lock<std::mutex>& lk, int a, int s) {
  auto ready = [&] {
    const slot_state& x = arrays_[a].slots[s];
    return !error_.empty() || (x.st != state::reading && x.st != state::writing);
  };
  if (!ready()) {
    const auto t0 = std::chrono::steady_clock::now();
    cv_.wait(lk, ready);
    waited_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  check();
}

// Slot s's dirty plane copied into a write buffer for the writer; the slot is free again.
void plane_store::start_write(std::unique_lock<std::mutex>& lk, int a, int s) {
  slot_state& x = arrays_[a].slots[s];
  x.dirty = false, x.st = state::writing;
  if (free_.empty()) {
    const auto t0 = std::chrono::steady_clock::now();
    cv_.wait(lk, [&] { return !error_.empty() || !free_.empty(); });
    waited_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (free_.empty()) return x.st = state::resident, void();  // an I/O error: it says so later
  }
  const int b = free_.back();
  free_.pop_back();
  array& r = arrays_[a];
  const int K = x.plane;
  lk.unlock();
  std::memcpy(pool_[b], r.mem + std::size_t(s) * r.stride, r.bytes);
  lk.lock();
  x.st = state::resident;
  writes_.push_back({a, K, s, b});
  cv_.notify_all();
}

// Plane K into its slot: the slot's old plane written back first if dirty.
void plane_store::start_read(std::unique_lock<std::mutex>& lk, int a, int K) {
  const int s = K & (ring_ - 1);
  wait_slot(lk, a, s);
  slot_state& x = arrays_[a].slots[s];
  if (x.plane == K) return;
  if (x.plane >= 0 && x.dirty) start_write(lk, a, s);
  x.plane = K, x.st = state::reading, x.dirty = false;
  reads_.push_back({a, K, s});
  cv_.notify_all();
}

void plane_store::need(int a, int K) {
  if (!files_) return;
  std::unique_lock<std::mutex> lk(m_);
  check();
  start_read(lk, a, K);
  wait_slot(lk, a, K & (ring_ - 1));
}

void plane_store::prefetch(int a, int K) {
  if (!files_) return;
  std::unique_lock<std::mutex> lk(m_);
  check();
  start_read(lk, a, K);
}

void plane_store::claim(int a, int K) {
  if (!files_) return;
  std::unique_lock<std::mutex> lk(m_);
  const int s = K & (ring_ - 1);
  wait_slot(lk, a, s);
  slot_state& x = arrays_[a].slots[s];
  if (x.plane == K) return;
  if (x.plane >= 0 && x.dirty) start_write(lk, a, s);
  x.plane = K, x.st = state::resident, x.dirty = false;
}

void plane_store::dirty(int a, int K) {
  if (!files_) return;
  std::lock_guard<std::mutex> lk(m_);
  slot_state& x = arrays_[a].slots[K & (ring_ - 1)];
  if (x.plane == K) x.dirty = true;
}

void plane_store::flush() {
  if (!files_) return;
  std::unique_lock<std::mutex> lk(m_);
  for (int a = 0; a < int(arrays_.size()); ++a)
    for (int s = 0; s < ring_; ++s) {
      wait_slot(lk, a, s);
      if (arrays_[a].slots[s].plane >= 0 && arrays_[a].slots[s].dirty) start_write(lk, a, s);
    }
  cv_.wait(lk,
           [&] { return !error_.empty() || (reads_.empty() && writes_.empty() && busy_ == 0); });
  if (!error_.empty()) throw output_error(error_);
}

void plane_store::swap(int a, int b) {
  flush();
  std::swap(arrays_[a], arrays_[b]);
}

void plane_store::read(int a, int K, void* out) {
  array& r = arrays_[a];
  if (!files_) {
    std::memcpy(out, r.mem + std::size_t(K) * r.stride, r.bytes);
    return;
  }
  need(a, K);
  std::memcpy(out, slot(a, K), r.bytes);
}

void plane_store::write(int a, int K, const void* in) {
  claim(a, K);
  std::memcpy(slot(a, K), in, arrays_[a].bytes);
  dirty(a, K);
}

// One transfer between plane r.K's record and slot r.s, through this thread's bounce buffer.
void plane_store::transfer(bool reading, const request& q) {
  array& r = arrays_[q.a];
  static thread_local std::unique_ptr<unsigned char, decltype(&std::free)> bounce(nullptr,
                                                                                  std::free);
  static thread_local std::size_t cap = 0;
  if (cap < r.record) bounce.reset(alloc_zeroed(r.record)), cap = r.record;
  unsigned char* buf = reading ? bounce.get() : pool_[q.buf];
  const off_t at = off_t(r.record) * q.K;
  unsigned char* s = r.mem + std::size_t(q.s) * r.stride;
  std::size_t done = 0;
  while (done < r.record) {
    const ssize_t k = reading ? ::pread(r.fd, buf + done, r.record - done, at + off_t(done))
                              : ::pwrite(r.fd, buf + done, r.record - done, at + off_t(done));
    if (k <= 0) {
      const int err = k < 0 ? errno : ENOSPC;
      if (k < 0 && err == EINTR) continue;
      throw output_error(why(err) + " while " + (reading ? "reading" : "writing") +
                         " the plane store file '" + (dir_ / r.name).string() + "'");
    }
    done += std::size_t(k);
  }
  if (!direct_) posix_fadvise(r.fd, at, off_t(r.record), POSIX_FADV_DONTNEED);
  if (reading) std::memcpy(s, buf, r.bytes);
  (reading ? read_ : written_) += r.record;
}

// The reader (or the writer): transfers in the order asked, until the store closes.
void plane_store::worker(bool reader) {
  std::deque<request>& queue = reader ? reads_ : writes_;
  std::unique_lock<std::mutex> lk(m_);
  for (;;) {
    cv_.wait(lk, [&] {
      if (stop_) return true;
      if (queue.empty()) return false;
      const request& q = queue.front();  // a read waits for the writes of its plane and slot;
      if (!reader)                       // a write for the one of its plane under way
        return std::none_of(inflight_.begin(), inflight_.end(),
                            [&](const request& w) { return w.a == q.a && w.K == q.K; });
      return !(writing(q.a, q.K) || arrays_[q.a].slots[q.s].st == state::writing);
    });
    if (stop_) return;
    const request q = queue.front();
    queue.pop_front();
    ++busy_;
    if (!reader) inflight_.push_back({q.a, q.K, q.s});
    lk.unlock();
    try {
      transfer(reader, q);
    } catch (const std::exception& e) {
      lk.lock();
      if (error_.empty()) error_ = e.what();
      if (!reader) free_.push_back(q.buf);
      --busy_;
      cv_.notify_all();
      continue;
    }
    lk.lock();
    --busy_;
    if (!reader) free_.push_back(q.buf);
    if (reader)
      arrays_[q.a].slots[q.s].st = state::resident;
    else
      for (auto it = inflight_.begin(); it != inflight_.end(); ++it)
        if (it->a == q.a && it->K == q.K) {
          inflight_.erase(it);
          break;
        }
    cv_.notify_all();
  }
}

bool plane_store::writing(int a, int K) const {
  for (const auto& w : writes_)
    if (w.a == a && w.K == K) return true;
  for (const auto& w : inflight_)
    if (w.a == a && w.K == K) return true;
  return false;
}

}  // namespace ff
