// CanSocket: socket(PF_CAN, SOCK_RAW, CAN_RAW), FD frames, filters, non-blocking I/O.
#include "can_socket.hpp"

#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

namespace exemplar::sim {

int64_t can_now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

namespace {
[[noreturn]] void fail(const std::string& ifname, const char* what) {
  throw std::runtime_error("CAN interface " + ifname + ": " + what + ": " + std::strerror(errno));
}
}  // namespace

CanSocket::CanSocket(const std::string& ifname, const std::vector<can_filter>& filters) : name_(ifname) {
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) fail(ifname, "socket(PF_CAN, SOCK_RAW, CAN_RAW) (does this kernel have CAN? tests/vcan/run.sh)");
  const int one = 1;
  const can_err_mask_t errmask = CAN_ERR_MASK;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &one, sizeof one) != 0) fail(ifname, "CAN_RAW_FD_FRAMES");
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                   static_cast<socklen_t>(filters.size() * sizeof(can_filter))) != 0)
    fail(ifname, "CAN_RAW_FILTER");
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errmask, sizeof errmask) != 0) fail(ifname, "CAN_RAW_ERR_FILTER");
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(::if_nametoindex(ifname.c_str()));
  if (addr.can_ifindex == 0) fail(ifname, "no such interface");
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) fail(ifname, "bind");
}

CanSocket::~CanSocket() {
  if (fd_ >= 0) ::close(fd_);
}

bool CanSocket::send(uint32_t id, const uint8_t* data, uint8_t len, int64_t deadline_us) {
  canfd_frame f{};
  f.can_id = id;
  f.len = len;
  f.flags = CANFD_BRS;
  std::memcpy(f.data, data, len);
  for (;;) {
    const ssize_t n = ::write(fd_, &f, CANFD_MTU);
    if (n == static_cast<ssize_t>(CANFD_MTU)) return true;
    if (n < 0 && (errno == ENOBUFS || errno == EAGAIN) && can_now_us() < deadline_us) {
      ++tx_retries_;
      continue;
    }
    ++tx_dropped_;
    return false;
  }
}

bool CanSocket::read(canfd_frame* f) {
  for (;;) {
    const ssize_t n = ::read(fd_, f, sizeof *f);
    if (n < 0) return false;  // EAGAIN: nothing (or an error: treated alike, the loop goes on)
    if (n != static_cast<ssize_t>(CANFD_MTU) && n != static_cast<ssize_t>(CAN_MTU)) continue;
    if (f->can_id & CAN_ERR_FLAG) {
      ++error_frames_;
      continue;
    }
    return true;
  }
}

}  // namespace exemplar::sim
