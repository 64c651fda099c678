// Fuzz harness: the simulator's LCM receive path. exemplar-sim receives two
// messages (sim/src/lcm_transport.cpp): joint_command_t on
// EXEMPLAR_JOINT_COMMAND (on_command) and the host's clock grants, sim_clock_t
// on EXEMPLAR_SIM_CLOCK (on_clock), each decoded by its lcm-gen C++ class
// (m.decode(data, 0, size) < 0: counted as an rx error).
// Input: the bytes of one received LCM message (the 8-byte type hash, then the
// fields; corpus: commands as exemplar-fw sends them, grants as the host
// sends them), decoded as each of the two (the hash lets at most one through).
// Invariants: a message that decodes has the size it says, re-encodes to the
// same bytes and decodes again to the same fields.
#include "exemplar/joint_command_t.hpp"
#include "exemplar/sim_clock_t.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#define FZ_CHECK(cond)                                                                   \
  do {                                                                                   \
    if (!(cond)) {                                                                       \
      std::fprintf(stderr, "%s:%d: invariant broken: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                      \
    }                                                                                    \
  } while (0)

// A sim_clock_t as on_clock takes it; 1 if it decoded.
static int clock_grant(const std::vector<uint8_t>& msg) {
  exemplar::sim_clock_t m;
  const int n = m.decode(msg.data(), 0, static_cast<int>(msg.size()));
  if (n < 0) return 0;
  FZ_CHECK(n <= static_cast<int>(msg.size()) && n == m.getEncodedSize());
  std::vector<uint8_t> again(static_cast<size_t>(n));
  FZ_CHECK(m.encode(again.data(), 0, n) == n);
  FZ_CHECK(std::memcmp(again.data(), msg.data(), static_cast<size_t>(n)) == 0);
  exemplar::sim_clock_t m2;
  FZ_CHECK(m2.decode(again.data(), 0, n) == n);
  FZ_CHECK(m2.utime == m.utime && m2.run_until_utime == m.run_until_utime);
  return 1;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 1 << 16) return 0;
  std::vector<uint8_t> msg(data, data + size);  // exactly the received bytes: ASan sees a read past them
  const int grant = clock_grant(msg);
  exemplar::joint_command_t m;
  const int n = m.decode(msg.data(), 0, static_cast<int>(msg.size()));
  if (n < 0) return 0;
  FZ_CHECK(!grant);  // two types' hashes: a message is one or the other
  FZ_CHECK(n <= static_cast<int>(size) && n == m.getEncodedSize());
  std::vector<uint8_t> again(static_cast<size_t>(n));
  FZ_CHECK(m.encode(again.data(), 0, n) == n);
  FZ_CHECK(std::memcmp(again.data(), msg.data(), static_cast<size_t>(n)) == 0);
  exemplar::joint_command_t m2;
  FZ_CHECK(m2.decode(again.data(), 0, n) == n);
  FZ_CHECK(m2.utime == m.utime && m2.step == m.step && m2.sequence == m.sequence && m2.mode == m.mode &&
           m2.num_joints == m.num_joints && std::memcmp(m2.torque, m.torque, sizeof m.torque) == 0);
  return 0;
}
