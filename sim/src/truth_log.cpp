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
  // Not the loop's SCHED_FIFO (inherited when --fifo set it first): the file can wait.
  sched_param normal{};
  (void)pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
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
