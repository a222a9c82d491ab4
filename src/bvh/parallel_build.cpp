// The oneTBB side of the parallel building blocks declared in
// top_down_builder.hpp (run_build_arena, fork_join, for_each_chunk), shared
// by every top-down builder. Kept out of the header so that the installed
// headers need only the standard library.
#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include "top_down_builder.hpp"

namespace rtaccel::bvh {

void run_build_arena(unsigned threads, FunctionRef<void()> body) {
  if (threads == 1) {
    body();
    return;
  }
  tbb::task_arena arena(threads == 0 ? tbb::task_arena::automatic : static_cast<int>(threads));
  arena.execute([&] { body(); });
}

void fork_join(FunctionRef<void()> first, FunctionRef<void()> second) { tbb::parallel_invoke(first, second); }

void for_each_chunk(std::size_t count, std::size_t chunk_size,
                    FunctionRef<void(std::size_t, std::size_t, std::size_t)> body) {
  const std::size_t chunks = (count + chunk_size - 1) / chunk_size;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks, 1), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t chunk = range.begin(); chunk != range.end(); ++chunk)
      body(chunk, chunk * chunk_size, std::min(count, (chunk + 1) * chunk_size));
  });
}

}  // namespace rtaccel::bvh
