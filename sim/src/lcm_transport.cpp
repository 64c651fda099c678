// LcmTransport: publish, poll and decode.
#include "lcm_transport.hpp"

#include "lcm_channel_filter.h"

#include <poll.h>
#include <time.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace exemplar::sim {

LcmTransport::LcmTransport(const std::string& url) : lcm_(url) {
  if (!lcm_.good()) throw std::runtime_error("cannot open LCM on '" + (url.empty() ? std::string("(default)") : url) + "'");
  lcm_.subscribe(channel::kJointCommand, &LcmTransport::on_command, this);
  lcm_.subscribe(channel::kSimClock, &LcmTransport::on_clock, this);
  // Only joint_command_t and sim_clock_t reach this process (lcm_channel_filter.h): without the filter each
  // step also woke it for its own joint state and truth looped back and the firmware's
  // telemetry and status. EXEMPLAR_LCM_FILTER=0 leaves it off (for A/B timing).
  const char* off = std::getenv("EXEMPLAR_LCM_FILTER");
  const char* const wanted[] = {channel::kJointCommand, channel::kSimClock};
  (void)lcm_.getFileno();  // the receive socket exists from here
  if (!(off && std::strcmp(off, "0") == 0) && lcm_channel_filter_attach(wanted, 2) < 0)
    throw std::runtime_error("cannot attach the LCM channel filter on '" + url + "'");
}

void LcmTransport::on_command(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  exemplar::joint_command_t m;
  if (m.decode(rbuf->data, 0, rbuf->data_size) < 0) {
    ++rx_errors_;
    return;
  }
  inbox_.push_back(m);
}

void LcmTransport::on_clock(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  exemplar::sim_clock_t m;
  if (m.decode(rbuf->data, 0, rbuf->data_size) < 0 || m.run_until_utime < 0) {
    ++rx_errors_;
    return;
  }
  clock_grant_us_ = std::max(clock_grant_us_, m.run_until_utime);  // a grant never takes time back
}

bool LcmTransport::poll(int64_t timeout_us) {
  const size_t before = inbox_.size();
  struct pollfd fd = {lcm_.getFileno(), POLLIN, 0};
  const int64_t t = timeout_us > 0 ? timeout_us : 0;
  const struct timespec ts = {static_cast<time_t>(t / 1000000), static_cast<long>((t % 1000000) * 1000)};
  if (::ppoll(&fd, 1, &ts, nullptr) > 0 && (fd.revents & POLLIN)) {
    lcm_.handle();
    while (true) {  // drain what else is queued, without blocking
      struct pollfd again = {lcm_.getFileno(), POLLIN, 0};
      if (::poll(&again, 1, 0) <= 0 || !(again.revents & POLLIN)) break;
      lcm_.handle();
    }
  }
  return inbox_.size() > before;
}

std::vector<exemplar::joint_command_t> LcmTransport::take_commands() {
  std::vector<exemplar::joint_command_t> out;
  out.swap(inbox_);
  return out;
}

}  // namespace exemplar::sim
