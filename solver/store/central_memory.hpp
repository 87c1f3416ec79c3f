// --central-memory SIZE: what the streamed step keeps in memory with its lattice in files, and
// the ring of b planes per array that fits a given size (b a power of two dividing N, as the
// paper's KX = MOD b (K); at least 8).
#pragma once
#include <cstddef>
#include <string>

namespace ff {

// "64M", "1G", "512K", "4096" (bytes; K, M, G are powers of 1024). input_error when malformed.
std::size_t parse_size(const std::string& s);
// "32 MiB", "1.5 GiB"...
std::string format_size(std::size_t bytes);

// The bytes the streamed step holds for a lattice of n^3 in files with rings of b planes, on
// `threads` threads, elem bytes a value (the plane store's rings and the windows beside them).
std::size_t central_bytes(int n, std::size_t elem, int ring, int threads);

// The largest ring b (power of two, b | n, 8 <= b <= n) whose central_bytes fit `limit`;
// input_error naming the smallest size that works when none does.
int ring_for(int n, std::size_t elem, int threads, std::size_t limit);

}  // namespace ff
