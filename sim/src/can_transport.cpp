// CanTransport: sockets, lockstep assembly of the five SERVO frames, the
// drives' frames out, fault injection (can_transport.hpp).
#include "can_transport.hpp"

#include "can_frames.hpp"

#include <poll.h>
#include <time.h>

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace exemplar::sim {
namespace {

constexpr int kHeartbeatSteps = static_cast<int>(EXEMPLAR_CAN_HEARTBEAT_CYCLE_TIME_MS);  // at 1 kHz
constexpr int64_t kTxBudgetUs = 300;    // ENOBUFS retries of one state's frames stop after this
constexpr uint32_t kUnusedCmd = EXEMPLAR_CAN_CMD_MASK;  // bad_frames: an id no node sends (test_can_dbc.py)

can_filter node_filter(uint32_t node) {
  return can_filter{EXEMPLAR_CAN_ID(node, 0), EXEMPLAR_CAN_NODE_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG};
}

std::string bus_name(int b) { return exemplar_can_buses[b].name; }

std::string drive_list(int bus) {
  std::ostringstream s;
  const exemplar_can_bus& b = exemplar_can_buses[bus];
  for (unsigned i = 0; i < b.joint_count; ++i)
    s << (i ? ", " : "") << exemplar_can_joints[b.joints[i]].name << " (" << int(exemplar_can_joints[b.joints[i]].node_id) << ")";
  return s.str();
}

}  // namespace

CanTransport::CanTransport(const CanOptions& options, const std::string& lcm_url, std::ostream& log)
    : options_(options), lcm_(lcm_url), log_(log),
      fault_started_(options.faults.size(), false), fault_ended_(options.faults.size(), false) {
  if (options_.interfaces.size() != static_cast<size_t>(kCanBuses))
    throw std::runtime_error("--can-if needs " + std::to_string(kCanBuses) + " interfaces, one per bus (torso, r_shoulder, "
                             "r_forearm, l_shoulder, l_forearm), got " + std::to_string(options_.interfaces.size()));
  for (int b = 0; b < kCanBuses; ++b) {
    std::vector<can_filter> filters{node_filter(EXEMPLAR_CAN_NODE_FW_SERVO),
                                    can_filter{EXEMPLAR_CAN_FW_HEARTBEAT_FRAME_ID, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG}};
    for (unsigned i = 0; i < exemplar_can_buses[b].joint_count; ++i)
      filters.push_back(node_filter(exemplar_can_joints[exemplar_can_buses[b].joints[i]].node_id));
    buses_.push_back(std::make_unique<CanSocket>(options_.interfaces[static_cast<size_t>(b)], filters));
  }
  for (const CanFault& f : options_.faults) log_ << "exemplar-sim: CAN fault planned: " << describe(f) << std::endl;
}

std::string CanTransport::command_source() const {
  std::ostringstream s;
  s << "on ";
  for (size_t i = 0; i < options_.interfaces.size(); ++i) s << (i ? "," : "") << options_.interfaces[i];
  s << (options_.lockstep ? " (all five buses, seq = step mod 256)" : "");
  return s.str();
}

std::string CanTransport::counters() const {
  int64_t retries = 0, dropped = 0, errors = 0;
  for (const auto& b : buses_) {
    retries += b->tx_retries();
    dropped += b->tx_dropped();
    errors += b->error_frames();
  }
  std::ostringstream s;
  s << "can: " << servo_frames_ << " SERVO frames, " << stale_ << " stale, " << late_bus_steps_ << " late-bus steps, "
    << bad_length_ << " bad length, " << unknown_id_ << " unknown id, " << wrong_bus_ << " wrong bus, " << bad_value_
    << " bad value, " << requests_ << " requests, " << fw_heartbeats_ << " FW heartbeats, " << errors
    << " error frames, " << retries << " tx retries, " << dropped << " tx dropped";
  return s.str();
}

void CanTransport::send(int bus, const TxFrame& f, int64_t deadline_us) {
  buses_[static_cast<size_t>(bus)]->send(f.id, f.data, f.len, deadline_us);
}

void CanTransport::queue(int bus, const TxFrame& f) {
  buses_[static_cast<size_t>(bus)]->queue(f.id, f.data, f.len);
}

void CanTransport::apply_faults(int64_t step) {
  const double t = static_cast<double>(step) * options_.step_s + 1e-9;
  for (size_t i = 0; i < options_.faults.size(); ++i) {
    const CanFault& f = options_.faults[i];
    const int j = can_joint_of_node(f.node);
    if (!fault_started_[i] && t >= f.time) {
      fault_started_[i] = true;
      log_ << "exemplar-sim: CAN fault at step " << step << ": " << describe(f) << std::endl;
      if (f.kind == CanFault::Kind::DriveSilent) drives_.set_silent(j, true);
      if (f.kind == CanFault::Kind::DriveError) drives_.latch_error(j, f.bit);
      if (f.kind == CanFault::Kind::BadFrames) bad_frame_steps_left_ = std::max(bad_frame_steps_left_, f.count);
    }
    if (fault_started_[i] && !fault_ended_[i] && f.kind == CanFault::Kind::DriveSilent && f.duration >= 0 &&
        t >= f.time + f.duration) {
      fault_ended_[i] = true;
      drives_.set_silent(j, false);
      log_ << "exemplar-sim: CAN fault over at step " << step << ": drive node " << f.node << " sends again" << std::endl;
    }
  }
}

void CanTransport::publish(const exemplar::joint_state_t& m) {
  if (m.step != published_step_) {
    published_step_ = m.step;
    composed_ = false;
    for (auto& p : pending_) p.reset();
    pending_count_ = 0;
  }
  apply_faults(m.step);
  if (bad_frame_steps_left_ > 0) {
    --bad_frame_steps_left_;
    for (int b = 0; b < kCanBuses; ++b) {
      const int j = exemplar_can_buses[b].joints[0];
      TxFrame f = feedback_frame(j, static_cast<uint8_t>(m.step & 0xFF), true, false, 0, 0, 0);
      f.len = 5;  // FEEDBACK is 8 bytes
      queue(b, f);
      f.id = EXEMPLAR_CAN_ID(exemplar_can_joints[j].node_id, kUnusedCmd);
      f.len = 8;
      queue(b, f);
    }
  }
  if (m.step % kHeartbeatSteps == 0) {
    for (int j = 0; j < kCanJoints; ++j)
      if (!drives_.status(j).silent) queue(exemplar_can_joints[j].bus, heartbeat_frame(j, drives_.status(j), heartbeat_counter_));
    queue(EXEMPLAR_CAN_BUS_TORSO, vision_heartbeat_frame(vision_counter_++));
    ++heartbeat_counter_;
  }
  for (int j = 0; j < kCanJoints && j < m.num_joints; ++j) {
    const DriveStatus& s = drives_.status(j);
    if (s.silent) continue;
    const bool limp = ((m.drive_flags >> j) & 1) != 0 || s.limp;
    queue(exemplar_can_joints[j].bus,
          feedback_frame(j, static_cast<uint8_t>(m.step & 0xFF), limp, s.error_bits != 0, m.position[j], m.velocity[j], m.torque[j]));
  }
  const int64_t deadline = can_now_us() + kTxBudgetUs;
  for (auto& bus : buses_) bus->flush(deadline);  // one sendmmsg per bus (can_socket.hpp)
}

void CanTransport::publish(const exemplar::box_state_t& m) {
  send(EXEMPLAR_CAN_BUS_TORSO, box_state_frame(m, box_seq_++), can_now_us() + kTxBudgetUs);
}

void CanTransport::take_servo(int bus, const ServoCommand& c) {
  ++servo_frames_;
  if (!options_.lockstep) {
    drives_.servo(bus, c);
    fresh_ = true;
    return;
  }
  if (composed_ || published_step_ < 0 || c.seq != static_cast<uint8_t>(published_step_ & 0xFF)) {
    ++stale_;  // an answer to an earlier step (or this one's, after it was made)
    return;
  }
  if (!pending_[bus]) {
    if (pending_count_++ == 0) first_pending_us_ = can_now_us();
  }
  pending_[bus] = c;
}

void CanTransport::compose_if_ready(int64_t now_us) {
  if (!options_.lockstep) {
    if (fresh_) inbox_.push_back(drives_.command(published_step_));
    fresh_ = false;
    return;
  }
  if (composed_ || pending_count_ == 0) return;
  if (pending_count_ < kCanBuses && now_us < first_pending_us_ + options_.bus_grace_us) return;
  if (pending_count_ < kCanBuses) ++late_bus_steps_;
  for (int b = 0; b < kCanBuses; ++b)
    if (pending_[b]) drives_.servo(b, *pending_[b]);
  inbox_.push_back(drives_.command(published_step_));
  composed_ = true;
}

void CanTransport::handle(int bus, const canfd_frame& f) {
  const RxFrame r = classify(f.can_id, f.data, f.len, bus);
  const char* bad = nullptr;
  switch (r.kind) {
    case RxFrame::Kind::Servo: take_servo(bus, r.servo); return;
    case RxFrame::Kind::ClearErrors:
      ++requests_;
      if (drives_.status(r.joint).error_bits)
        log_ << "exemplar-sim: REQUEST CLEAR_ERRORS: " << exemplar_can_joints[r.joint].name << " (node "
             << int(exemplar_can_joints[r.joint].node_id) << ") errors cleared" << std::endl;
      drives_.clear_errors(r.joint);
      return;
    case RxFrame::Kind::RequestNone: ++requests_; return;
    case RxFrame::Kind::FwHeartbeat: ++fw_heartbeats_; return;
    case RxFrame::Kind::BadLength: ++bad_length_; bad = "a bad length"; break;
    case RxFrame::Kind::UnknownId: ++unknown_id_; bad = "an id the drives do not take"; break;
    case RxFrame::Kind::WrongBus: ++wrong_bus_; bad = "a frame of another bus"; break;
    case RxFrame::Kind::BadValue: ++bad_value_; bad = "a bad value"; break;
  }
  if (!reported_bad_) {
    reported_bad_ = true;
    log_ << "exemplar-sim: ignoring a CAN frame with " << bad << " (id 0x" << std::hex << f.can_id << std::dec << ", "
         << int(f.len) << " bytes) on " << options_.interfaces[static_cast<size_t>(bus)]
         << ": counted, reported once (end summary, sim_status_t)" << std::endl;
  }
}

void CanTransport::drain(int bus) {
  canfd_frame f;
  while (buses_[static_cast<size_t>(bus)]->read(&f)) handle(bus, f);
}

bool CanTransport::poll(int64_t timeout_us) {
  const int64_t deadline = can_now_us() + std::max<int64_t>(0, timeout_us);
  for (;;) {
    for (int b = 0; b < kCanBuses; ++b) drain(b);
    const int64_t grant = lcm_.clock_grant_us();
    (void)lcm_.poll(0);  // the host's clock grants come over LCM
    const int64_t now = can_now_us();
    compose_if_ready(now);
    if (!inbox_.empty()) return true;
    if (lcm_.clock_grant_us() != grant) return false;  // a new grant: the loop looks again
    if (now >= deadline) return false;
    int64_t wait = deadline - now;
    if (options_.lockstep && pending_count_ > 0 && !composed_)
      wait = std::min(wait, std::max<int64_t>(0, first_pending_us_ + options_.bus_grace_us - now));
    pollfd fds[kCanBuses + 1];
    for (int b = 0; b < kCanBuses; ++b) fds[b] = pollfd{buses_[static_cast<size_t>(b)]->fd(), POLLIN, 0};
    fds[kCanBuses] = pollfd{lcm_.lcm().getFileno(), POLLIN, 0};
    const timespec ts = {static_cast<time_t>(wait / 1000000), static_cast<long>((wait % 1000000) * 1000)};
    ::ppoll(fds, kCanBuses + 1, &ts, nullptr);
  }
}

std::vector<exemplar::joint_command_t> CanTransport::take_commands() {
  std::vector<exemplar::joint_command_t> out;
  out.swap(inbox_);
  return out;
}

int32_t CanTransport::drive_step(Eigen::VectorXd& tau, bool loop_limp) {
  const int32_t mask = drives_.step(tau, loop_limp);
  for (const auto& [bus, tripped] : drives_.take_watchdog_events()) {
    if (tripped)
      log_ << "exemplar-sim: bus " << bus_name(bus) << " (" << options_.interfaces[static_cast<size_t>(bus)] << "): no SERVO frame for "
           << kCanWatchdogSteps << " steps at step " << published_step_ << ": drives " << drive_list(bus)
           << " limp (watchdog)" << std::endl;
    else
      log_ << "exemplar-sim: bus " << bus_name(bus) << ": SERVO frames again at step " << published_step_
           << ": watchdog cleared" << std::endl;
  }
  return mask;
}

}  // namespace exemplar::sim
