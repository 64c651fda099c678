// One SocketCAN raw socket bound to one interface (one bus): CAN FD frames
// (CAN_RAW_FD_FRAMES), non-blocking, the kernel's receive filters, error
// frames delivered and counted, and sends that never block: ENOBUFS/EAGAIN is
// retried until a deadline given by the caller, then the frame is dropped and
// counted. can/examples/can_ping.c is the same in C.
// System calls are batched, for guest kernels where each costs tens of
// microseconds (user-mode Linux, tests/vcan/README.md): queue() holds frames
// until flush() sends them with one sendmmsg, and read() takes what waits with
// one recvmmsg (a batch that came back short says the socket was empty, so the
// read after it answers "none" without asking the kernel again).
#pragma once

#include <linux/can.h>

#include <cstdint>
#include <string>
#include <vector>

namespace exemplar::sim {

class CanSocket {
 public:
  // Throws std::runtime_error (with the errno text) if the interface or the
  // socket cannot be had.
  CanSocket(const std::string& ifname, const std::vector<can_filter>& filters);
  ~CanSocket();
  CanSocket(const CanSocket&) = delete;
  CanSocket& operator=(const CanSocket&) = delete;

  int fd() const { return fd_; }
  const std::string& name() const { return name_; }

  // One CAN FD frame with bit-rate switch. Returns false if dropped (tx
  // queue still full at deadline_us of the steady clock, or another error).
  bool send(uint32_t id, const uint8_t* data, uint8_t len, int64_t deadline_us);
  // Holds one frame for the next flush (frames go out in the order queued).
  void queue(uint32_t id, const uint8_t* data, uint8_t len);
  // Sends every queued frame (sendmmsg, retried as send() is); the number dropped.
  int flush(int64_t deadline_us);
  // One received frame if there is one (never waits). Error frames are
  // counted and skipped.
  bool read(canfd_frame* f);

  int64_t tx_retries() const { return tx_retries_; }
  int64_t tx_dropped() const { return tx_dropped_; }
  int64_t error_frames() const { return error_frames_; }

 private:
  static constexpr int kRxBatch = 16;
  int fd_ = -1;
  std::string name_;
  std::vector<canfd_frame> tx_;
  canfd_frame rx_[kRxBatch];
  int rx_len_[kRxBatch] = {};
  int rx_count_ = 0, rx_next_ = 0;
  bool rx_empty_ = false;
  int64_t tx_retries_ = 0, tx_dropped_ = 0, error_frames_ = 0;
};

// Steady clock, microseconds (the clock of the send deadlines).
int64_t can_now_us();

}  // namespace exemplar::sim
