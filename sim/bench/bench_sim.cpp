// make bench: steps per second of the simulator with the full humanoid and the
// box in contact (the shipped plan's first posture, the right hand pressing 10 N
// on the box's side under PD + gravity compensation + J^T f, the box on its
// four bottom corners), for both ODE steppers, with their accuracy:
//   physics    SimWorld::step alone
//   lockstep   the whole loop (sensors, LCM encode/publish/decode, lockstep
//              wait) against an in-process peer over memq://
// Goal (issue 5): 10,000 steps/s on one core, 10 x real time at 1 kHz.
#include "lcm_transport.hpp"
#include "sim_inputs.hpp"
#include "sim_loop.hpp"
#include "sim_world.hpp"
#include "state_publisher.hpp"

#include "exemplar/planner/plan_pipeline.hpp"
#include "exemplar/planner/problem_json.hpp"
#include "exemplar/robot/robot_model.hpp"

#include <atomic>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

using namespace exemplar;
using namespace exemplar::sim;

namespace {

struct Setup {
  SimInputs in;
  RobotModel model = RobotModel::load(EXEMPLAR_DATA "/robot/humanoid.urdf");
  Eigen::VectorXd kp, kd, hold;  // PD gains (wrist_yaw kd 0.4: its 1 kHz limit) and the held torque
};

Setup make_setup() {
  Setup s;
  InputPaths p;
  p.robot = EXEMPLAR_DATA "/robot/humanoid.urdf";
  p.scene = EXEMPLAR_DATA "/scene.json";
  p.target = EXEMPLAR_DATA "/targets/box-30x52.json";
  s.in = load_inputs(p);
  const Demonstration demo = parse_demonstration(read_json_file(EXEMPLAR_DATA "/demonstration.json"));
  const Plan plan = make_plan(demo, s.in.target, s.model, s.in.scene);
  const Eigen::Index n = static_cast<Eigen::Index>(s.in.robot.dof());
  s.in.q0 = plan.q.row(0).transpose();
  s.kp.resize(n);
  s.kd.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    s.kp(j) = plan.table.kp[static_cast<size_t>(j)];
    s.kd(j) = plan.table.kd[static_cast<size_t>(j)];
  }
  s.kd(7) = s.kd(14) = std::min(s.kd(7), 0.4);
  // Hold the posture and press the right hand 10 N on the box's right face (below the 7.9 N m
  // that would tip it: the weight's torque about the pivot).
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  s.hold = s.model.inverse_dynamics(s.in.q0, zero, zero) +
           s.model.contact_torques(s.in.q0, 10 * (-s.in.scene.plane_x), Eigen::Vector3d::Zero());
  // The shipped plan's left forearm starts inside the box (sim/README.md): arms pass through it here.
  s.in.scenario.arms_with_box = false;
  return s;
}

Eigen::VectorXd control(const Setup& s, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  return s.kp.cwiseProduct(s.in.q0 - q) - s.kd.cwiseProduct(qd) + s.hold;
}

// CPU time of this thread: "steps per second on one core" even when the machine
// is shared (wall-clock rates are printed too, for the lockstep loop).
double cpu_seconds() {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double median3(double a, double b, double c) { return std::max(std::min(a, b), std::min(std::max(a, b), c)); }

void bench_physics(const Setup& s, Stepper stepper, const char* name, int steps, double* rate_out) {
  WorldOptions o;
  o.stepper = stepper;
  SimWorld w(s.in.robot, s.in.q0, s.in.scene, s.in.target, s.in.scenario, o);
  int hand_steps = 0, table_min = 99;
  double force = 0;
  double worst_hand = 0, worst_gap = 0;
  double busy = 0;
  for (int k = 0; k < steps; ++k) {
    const Eigen::VectorXd tau = control(s, w.robot().q(), w.robot().qd());
    const double t0 = cpu_seconds();
    w.step(tau);
    busy += cpu_seconds() - t0;
    if (w.contacts().hands()[0].active) ++hand_steps;
    force += w.contacts().hands()[0].force.norm();
    if (k > 0) table_min = std::min(table_min, w.contacts().table_contacts());  // step 0: the box starts just touching
    if (k % 50 == 0) {
      const Eigen::VectorXd q = w.robot().q();
      for (int h = 0; h < 2; ++h)
        worst_hand = std::max(worst_hand, (w.robot().hand_center(h) - s.model.hand_center(q, h == 0 ? Hand::Right : Hand::Left)).norm());
      for (size_t j = 0; j < w.robot().dof(); ++j) {
        dVector3 a, b;
        dJointGetHingeAnchor(w.robot().joint(static_cast<int>(j)), a);
        dJointGetHingeAnchor2(w.robot().joint(static_cast<int>(j)), b);
        worst_gap = std::max(worst_gap, std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2])));
      }
    }
  }
  *rate_out = steps / busy;
  if (!name) return;
  std::printf("  physics  %-22s %8.0f steps/s  (%5.1f us/step; right hand on the box %3.0f%% of steps at %.1f N mean, box on >= %d corners,"
              " theta at end %.4f rad; hand vs KDL %.3f mm, joint gap %.4f mm)\n",
              name, *rate_out, 1e6 * busy / steps, 100.0 * hand_steps / steps, force / steps, table_min, w.box().theta(), 1e3 * worst_hand,
              1e3 * worst_gap);
}

double bench_lockstep(const Setup& s, int steps, double* wall_rate) {
  SimWorld w(s.in.robot, s.in.q0, s.in.scene, s.in.target, s.in.scenario);
  LcmTransport transport("memq://");
  StatePublisher publisher(w, transport, 1, nullptr);
  // The peer: answers each joint state on the same (single-threaded) memq LCM.
  struct Peer {
    const Setup* s;
    lcm::LCM* lcm;
    int64_t answered = 0;
    void on_state(const lcm::ReceiveBuffer*, const std::string&, const joint_state_t* m) {
      const Eigen::Index n = m->num_joints;
      Eigen::VectorXd q(n), qd(n);
      for (Eigen::Index j = 0; j < n; ++j) { q(j) = m->position[j]; qd(j) = m->velocity[j]; }
      const Eigen::VectorXd tau = control(*s, q, qd);
      joint_command_t c{};
      c.utime = m->utime;
      c.step = m->step;
      c.sequence = answered++;
      c.mode = joint_command_t::MODE_TORQUE;
      c.num_joints = static_cast<int8_t>(n);
      for (Eigen::Index j = 0; j < n; ++j) c.torque[j] = static_cast<float>(tau(j));
      lcm->publish(channel::kJointCommand, &c);
    }
  } peer{&s, &transport.lcm()};
  transport.lcm().subscribe(channel::kJointState, &Peer::on_state, &peer);
  LoopOptions lo;
  lo.lockstep = true;
  lo.duration = steps * w.dt();
  std::ostringstream quiet;
  SimLoop loop(w, publisher, transport, lo, quiet);
  std::atomic<bool> stop{false};
  const double c0 = cpu_seconds();
  const LoopStats st = loop.run(stop);
  const double cpu = cpu_seconds() - c0;
  if (st.commanded_steps != steps) std::printf("  lockstep: only %lld of %d steps under command\n", static_cast<long long>(st.commanded_steps), steps);
  *wall_rate = st.steps / st.wall_seconds;
  return st.steps / cpu;
}

}  // namespace

int main(int argc, char** argv) {
  int steps = 10000;
  bool lockstep_only = false;  // python -m exemplar.run.bench: the in-process rate to hold the closed loop's against
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--steps") && i + 1 < argc) steps = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--lockstep-only")) lockstep_only = true;
  }
  const Setup s = make_setup();
  if (lockstep_only) {
    double wall_rate = 0;
    const double cpu_rate = bench_lockstep(s, steps, &wall_rate);
    std::printf("lockstep_in_process steps %d steps_per_wall_s %.1f steps_per_cpu_s %.1f\n", steps, wall_rate, cpu_rate);
    return 0;
  }
  std::printf("exemplar-bench-sim: full humanoid (17 joints) and the 0.30 x 0.52 m box on the table, right hand pressing, "
              "%d steps of 1 ms; steps per CPU second of one thread (goal 10000 on one core)\n", steps);
  // Each line: the median of three runs (the machine may be shared); the first run also prints its details.
  double r[3];
  for (const auto& [stepper, name] : {std::pair{Stepper::Full, "dWorldStep"}, std::pair{Stepper::Quick, "dWorldQuickStep (50 it)"}}) {
    for (int i = 0; i < 3; ++i) bench_physics(s, stepper, i == 0 ? name : nullptr, steps, &r[i]);
    std::printf("  physics  %-22s %8.0f steps/s  median of 3\n", name, median3(r[0], r[1], r[2]));
  }
  double wall[3];
  for (int i = 0; i < 3; ++i) r[i] = bench_lockstep(s, steps, &wall[i]);
  const double lockstep = median3(r[0], r[1], r[2]);
  std::printf("  lockstep %-22s %8.0f steps/s  median of 3 per CPU second, %.0f per wall second (sensors, LCM encode/decode,"
              " lockstep wait; memq:// peer in-process, truth every step)\n",
              "dWorldStep", lockstep, median3(wall[0], wall[1], wall[2]));
  std::printf("  goal 10000 steps/s: %s\n", lockstep >= 10000 ? "met" : "NOT met on this machine now");
  return 0;
}
