// TruthLog: encode and append one event.
#include "truth_log.hpp"

#include "lcm_transport.hpp"

#include <stdexcept>

namespace exemplar::sim {

TruthLog::TruthLog(const std::string& path) : file_(std::make_unique<lcm::LogFile>(path, "w")) {
  if (!file_->good()) throw std::runtime_error("cannot create the truth log '" + path + "'");
}

void TruthLog::write(const exemplar::sim_truth_t& m) {
  const int size = m.getEncodedSize();
  buffer_.resize(static_cast<size_t>(size));
  m.encode(buffer_.data(), 0, size);
  lcm::LogEvent ev;
  ev.eventnum = 0;  // the writer numbers the events
  ev.timestamp = m.utime;
  ev.channel = channel::kSimTruth;
  ev.datalen = size;
  ev.data = buffer_.data();
  file_->writeEvent(&ev);
}

}  // namespace exemplar::sim
