// --log-truth: sim_truth_t written to an LCM log file (lcm.EventLog in
// Python), channel EXEMPLAR_SIM_TRUTH, each event stamped with the message's
// own utime so that a lockstep run's log is identical byte for byte.
//
// The file is written by a thread of its own: write() only encodes the message
// and queues it. The simulator's loop calls write() every tick, and in real
// time a write(2) that the kernel throttles while dirty pages are flushed can
// block for tens of milliseconds, which the firmware sees as stale joint states.
// Events reach the file in the order write() was called; the destructor (or
// close()) writes what is queued and closes the file.
#pragma once

#include "exemplar/sim_truth_t.hpp"

#include <lcm/lcm-cpp.hpp>

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace exemplar::sim {

class TruthLog {
 public:
  explicit TruthLog(const std::string& path);  // throws std::runtime_error if it cannot be created
  ~TruthLog();
  TruthLog(const TruthLog&) = delete;
  TruthLog& operator=(const TruthLog&) = delete;

  void write(const exemplar::sim_truth_t& m);  // queues the event; never touches the file
  void close();                                // writes what is queued, then closes (idempotent)

 private:
  struct Event {
    int64_t utime;
    std::vector<uint8_t> bytes;
  };
  void run();

  std::unique_ptr<lcm::LogFile> file_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Event> queue_;
  std::vector<std::vector<uint8_t>> spare_;  // written events' buffers, reused by write()
  bool closing_ = false;
  std::thread writer_;
};

}  // namespace exemplar::sim
