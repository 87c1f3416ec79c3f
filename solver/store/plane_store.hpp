// The lattice's arrays as records of z-planes, the paper's SSD files: in memory every plane is
// resident (the arrays themselves: "let the files be arrays in memory"); in files each array
// keeps a ring of b planes in memory, plane K in slot K mod b (b a power of two dividing N), and
// an asynchronous reader and writer move planes between the ring and the file beside the
// computation. The step addresses a plane by its slot either way, through grid_shape::pmask.
#pragma once
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace ff {

// A file of the run could not be created, written or read (exit status 4).
struct output_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct store_options {
  bool files = false;         // false: every plane in memory
  std::filesystem::path dir;  // files: the directory that holds them
  int ring = 8;               // files: planes of each array in memory (a power of two dividing N)
  bool keep = false;          // files: leave them at the end
};

class plane_store {
 public:
  explicit plane_store(const store_options& o);
  ~plane_store();
  plane_store(const plane_store&) = delete;
  plane_store& operator=(const plane_store&) = delete;

  // An array of `planes` planes of `bytes` bytes each, slots `stride` bytes apart (a multiple of
  // 64). Zero-filled. Returns its id.
  int add(const std::string& name, std::size_t bytes, std::size_t stride, int planes);
  // Plane K's memory: in files its ring slot, valid once need() returned (or the plane was
  // written there and marked dirty).
  void* slot(int a, int K) const {
    const array& r = arrays_[a];
    return r.mem + (files_ ? std::size_t(K & (ring_ - 1)) : std::size_t(K)) * r.stride;
  }
  // Plane K resident in its slot (in files: read unless there, after writing back a dirty
  // plane that held the slot). The planes a step uses at once must map to different slots.
  void need(int a, int K);
  void prefetch(int a, int K);  // the same, without waiting
  // Plane K is about to be written whole (its old contents not needed): the slot is claimed
  // without a read.
  void claim(int a, int K);
  void dirty(int a, int K);  // plane K's slot was written: it goes back before the slot is reused
  void flush();              // every dirty plane written and every transfer done
  void swap(int a, int b);   // exchange the roles of two arrays (the READ and WRITE copies)
  void read(int a, int K, void* out);  // a copy of plane K, coherent with the ring
  void write(int a, int K, const void* in);

  // While deferred (inside a step's parallel region, where nothing may throw), an I/O error
  // stops the waits and is thrown by the next flush() instead.
  void defer_errors(bool d) { defer_ = d; }
  bool files() const { return files_; }
  int ring() const { return ring_; }
  std::size_t memory_bytes() const;  // what the arrays hold in memory
  std::uint64_t bytes_read() const { return read_; }
  std::uint64_t bytes_written() const { return written_; }
  double wait_seconds() const { return waited_; }  // the computation waiting for transfers

 private:
  enum class state { empty, reading, resident, writing };
  struct slot_state {
    int plane = -1;
    state st = state::empty;
    bool dirty = false;
  };
  struct array {
    std::string name;
    std::size_t bytes = 0, stride = 0, record = 0;
    int planes = 0, fd = -1;
    unsigned char* mem = nullptr;
    std::vector<slot_state> slots;
  };
  struct request {
    int a, K, s;
    int buf = -1;  // a write: its copy of the plane in the pool
  };
  void worker(bool reader);
  void start_read(std::unique_lock<std::mutex>& lk, int a, int K);
  void start_write(std::unique_lock<std::mutex>& lk, int a, int s);
  void wait_slot(std::unique_lock<std::mutex>& lk, int a, int s);
  void check();  // rethrows an I/O thread's error
  void transfer(bool reading, const request& r);
  bool writing(int a, int K) const;  // a write of plane K of a queued or under way

  bool files_;
  int ring_;
  bool keep_;
  bool direct_ = true;  // O_DIRECT: no page cache (else posix_fadvise drops each plane)
  std::filesystem::path dir_;
  std::vector<array> arrays_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<request> reads_, writes_;
  std::vector<request> inflight_;  // writes under way
  // Write buffers: a dirty plane is copied out of its slot at once (the slot is free again) and
  // written from here while the computation goes on.
  std::vector<unsigned char*> pool_;
  std::vector<int> free_;
  std::size_t pool_record_ = 0;
  int busy_ = 0;  // transfers under way
  std::string error_;
  bool stop_ = false, defer_ = false;
  std::atomic<std::uint64_t> read_{0}, written_{0};
  double waited_ = 0;
  std::vector<std::thread> io_;
};

}  // namespace ff
