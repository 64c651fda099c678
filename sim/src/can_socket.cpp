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
  queue(id, data, len);
  return flush(deadline_us) == 0;
}

void CanSocket::queue(uint32_t id, const uint8_t* data, uint8_t len) {
  canfd_frame& f = tx_.emplace_back();
  f = canfd_frame{};
  f.can_id = id;
  f.len = len;
  f.flags = CANFD_BRS;
  std::memcpy(f.data, data, len);
}

int CanSocket::flush(int64_t deadline_us) {
  const size_t n = tx_.size();
  std::vector<mmsghdr> m(n);
  std::vector<iovec> v(n);
  for (size_t i = 0; i < n; ++i) {
    v[i] = iovec{&tx_[i], CANFD_MTU};
    m[i] = mmsghdr{};
    m[i].msg_hdr.msg_iov = &v[i];
    m[i].msg_hdr.msg_iovlen = 1;
  }
  size_t sent = 0;
  int dropped = 0;
  while (sent < n) {
    const int r = ::sendmmsg(fd_, m.data() + sent, static_cast<unsigned>(n - sent), 0);
    if (r > 0) {
      sent += static_cast<size_t>(r);
      continue;
    }
    if (r < 0 && (errno == ENOBUFS || errno == EAGAIN) && can_now_us() < deadline_us) {
      ++tx_retries_;
      continue;
    }
    ++tx_dropped_;  // this frame is lost; the rest still go
    ++dropped;
    ++sent;
  }
  tx_.clear();
  return dropped;
}

bool CanSocket::read(canfd_frame* f) {
  for (;;) {
    if (rx_next_ == rx_count_) {
      if (rx_empty_) {  // the last look found the socket empty: say so once, look next time
        rx_empty_ = false;
        rx_count_ = rx_next_ = 0;
        return false;
      }
      mmsghdr m[kRxBatch] = {};
      iovec v[kRxBatch];
      for (int i = 0; i < kRxBatch; ++i) {
        v[i] = iovec{&rx_[i], sizeof rx_[i]};
        m[i].msg_hdr.msg_iov = &v[i];
        m[i].msg_hdr.msg_iovlen = 1;
      }
      const int r = ::recvmmsg(fd_, m, kRxBatch, MSG_DONTWAIT, nullptr);
      rx_next_ = 0;
      rx_count_ = r > 0 ? r : 0;
      if (rx_count_ == 0) return false;  // EAGAIN: nothing (or an error: treated alike, the loop goes on)
      rx_empty_ = rx_count_ < kRxBatch;
      for (int i = 0; i < rx_count_; ++i) rx_len_[i] = static_cast<int>(m[i].msg_len);
    }
    const int n = rx_len_[rx_next_];
    *f = rx_[rx_next_++];
    if (n != static_cast<int>(CANFD_MTU) && n != static_cast<int>(CAN_MTU)) continue;
    if (f->can_id & CAN_ERR_FLAG) {
      ++error_frames_;
      continue;
    }
    return true;
  }
}

}  // namespace exemplar::sim
