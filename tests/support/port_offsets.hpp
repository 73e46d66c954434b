#pragma once
// The port offsets a test's simulated cell tries: `slots` offsets `stride` apart from `base`, the first
// picked by the test process's id (so that parallel ctest jobs do not collide), another on each retry.
// Retries are needed: the cell's ports lie in the range the kernel also gives connections' local ports,
// so any of them may be taken at the moment a test starts. Each kind of test has a range of its own.
#include <unistd.h>

namespace skinlaser::test {

struct PortOffsets {
  int base = 2000;
  int slots = 250;
  int stride = 100;
  int salt = 1;  ///< multiplies the process id (tests of one kind started together spread apart)

  int at(int attempt) const { return base + static_cast<int>((::getpid() * salt + attempt * 13) % slots) * stride; }
};

}  // namespace skinlaser::test
