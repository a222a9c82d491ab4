// The bench's progress lines: "bench: [1/3] uniform:1000 | bvh-sah | build".
// progress_wanted() (bench.hpp) decides whether the CLI asks for them.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <string>

namespace rtaccel::bench {

class Progress {
 public:
  explicit Progress(std::ostream* out) : out_(out) {}  // nullptr: quiet
  // The "[index+1/count] spec" that prefixes the lines until the next scene.
  void scene(std::size_t index, std::size_t count, const std::string& spec);
  void say(const std::string& accel, const std::string& phase) const;

 private:
  std::ostream* out_;
  std::string prefix_;
};

}  // namespace rtaccel::bench
