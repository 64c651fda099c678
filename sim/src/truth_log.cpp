// TruthLog: encode and queue each event on the caller's thread; a writer
// thread appends them to the LCM log file.
#include "truth_log.hpp"

#include "lcm_transport.hpp"

#include <pthread.h>
#include <sched.h>

#include <stdexcept>
#include <utility>

namespace exemplar::sim {

TruthLog::TruthLog(const std::string& path) : file_(std::make_unique<lcm::LogFile>(path, "w")) {
  if (!file_->good()) throw std::runtime_error("cannot create the truth log '" + path + "'");
  writer_ = std::thread([this] { run(); });
}

TruthLog::~TruthLog() { close(); }

void TruthLog::write(const exemplar::sim_truth_t& m) {
  const int size = m.getEncodedSize();
  std::vector<uint8_t> bytes;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!spare_.empty()) {
      bytes = std::move(spare_.back());
      spare_.pop_back();
    }
  }
  bytes.resize(static_cast<size_t>(size));
  m.encode(bytes.data(), 0, size);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.push_back(Event{m.utime, std::move(bytes)});
  }
  wake_.notify_one();
}

void TruthLog::close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closing_) return;
    closing_ = true;
  }
  wake_.notify_one();
  if (writer_.joinable()) writer_.join();
  file_.reset();
}

void TruthLog::run() {
  // Under a SCHED_FIFO loop (--fifo) the writer runs SCHED_FIFO one level below it: the loop
  // preempts it, and no normal-priority process can preempt it while it holds a lock the loop
  // wants (the queue's mutex, the allocator's). As SCHED_OTHER beside a spinning process on
  // the real-time CPU, a write() here took up to 0.55 ms of wall time; the steps that made
  // the firmware fault joint_stale were slow elsewhere (LCM's publish; docs/realtime.md).
  // The thread starts with the loop's policy (inherited at creation): one level down from it.
  sched_param p{};
  int policy = SCHED_OTHER;
  if (pthread_getschedparam(pthread_self(), &policy, &p) == 0 && policy == SCHED_FIFO && p.sched_priority > 1) {
    --p.sched_priority;
    (void)pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  }
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return closing_ || !queue_.empty(); });
    if (queue_.empty()) return;  // closing, and everything is written
    Event ev = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    lcm::LogEvent le;
    le.eventnum = 0;  // the writer numbers the events
    le.timestamp = ev.utime;
    le.channel = channel::kSimTruth;
    le.datalen = static_cast<int32_t>(ev.bytes.size());
    le.data = ev.bytes.data();
    file_->writeEvent(&le);
    lock.lock();
    spare_.push_back(std::move(ev.bytes));
  }
}

}  // namespace exemplar::sim
