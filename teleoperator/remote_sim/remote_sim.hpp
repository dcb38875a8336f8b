#pragma once
// The remote mobile teleoperator and its world in Bullet (double precision, Featherstone).
//
// One btMultiBody tree holds the whole robot: a fixed root, the base on three driven joints
// (prismatic x, prismatic y in W', revolute yaw; velocity motors with the drive force/torque
// limits stand for the wheel drives, whose floor contact is not modelled), and the two 7-DOF arms
// as children of the base, so the base physically carries the arms and whatever they hold. Arm
// joints are position-controlled by btMultiBodyJointMotor with the motor force/torque limits and
// joint-limit constraints. The hands are compliant spheres (contact stiffness and damping).
//
// Grasp: a hand that touches a dynamic object while grip >= grasp.engage_grip holds it with a
// compliant grip, a spring-damper wrench between the hand point and the point of the object it
// grasped (translation and rotation; natural frequency grasp.bandwidth_hz for the object's mass
// and inertia, damping ratio grasp.damping_ratio), applied equal and opposite to hand and object.
// While held, the hand-object contact is switched off (the grip replaces it). The grasp ends when
// grip < grasp.release_grip, or the object slips: the grip wrench would exceed grasp.max_force_n
// or grasp.max_torque_nm. A compliant grip (rather than a rigid constraint) makes the load sharing
// of two hands on one object determinate, as it is for real grippers.
//
// The wrist wrench is what a gravity- and inertia-compensated force/torque sensor at the hand
// would read: contact impulses on the hand over the step plus the grip wrench, reported as the
// wrench the hand exerts ON the environment (force [N] and torque [N m] about the hand point H,
// in W'). Pushing a wall in +x gives force.x > 0; holding a box of mass m gives a total force.z
// of about +m g (the hands push the box up).
//
// Not real-time safe to construct (loads meshes, allocates). Step() allocates nothing itself;
// Bullet's solver arrays grow to their high-water mark with the first contacts.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "common/config/config.hpp"
#include "teleoperator/remote_model/remote_robot.hpp"
#include "teleoperator/remote_model/robot_model.hpp"
#include "teleoperator/remote_sim/scene.hpp"
#include "teleoperator/remote_sim/world.hpp"

namespace tp::remote {

// The Bullet backend's settings: the world (world.hpp) and its own section, `bullet:` in
// config/remote_sim.yaml (physics, arms, grasp, wrist_sensor).
struct RemoteSimConfig {
  std::string file;                 // the file it was loaded from ("" for defaults)
  RemoteRobotModel robot;
  Scene scene;
  // physics
  double time_step_s = 0.001;
  int solver_iterations = 50;
  // The solver stops iterating once the squared residual of its impulses falls below this (0: it
  // always runs solver_iterations). 1e-10 halves a step's cost with the contact, grasp and drive
  // tests unchanged; 1e-7 already fails the wall-contact and base-limit tests.
  double solver_residual_threshold = 1e-10;
  double gravity_mps2 = 9.81;
  double dynamic_margin_m = 0.001;  // collision margin of dynamic convex hulls (inflates them)
  double static_margin_m = 0.0;     // collision margin of static triangle meshes
  // Dynamic objects whose mesh is a box (every vertex a corner of its bounding box) collide as
  // Bullet's box primitive instead of a convex hull of the vertices (false: always the hull).
  bool box_primitives = true;
  // Every this many seconds of simulated time tp-remote-sim logs what its steps cost (thread CPU
  // per step, solver iterations and rows, contact points; RemoteSim::StepStats); 0: never.
  double profile_log_s = 0.0;
  // robot
  double initial_x = 0, initial_y = 0, initial_psi = 0;  // X_W'B at start [m, m, rad]
  double motor_time_constant_s = 0.01;  // arm joint servo: position error decays with this
  // grasp
  double engage_grip = 0.5, release_grip = 0.4;
  double grasp_contact_tolerance_m = 0.005;  // hand surface within this of the object counts as touching
  double grasp_bandwidth_hz = 15.0;          // natural frequency of the grip for the held object
  double grasp_rotation_bandwidth_hz = 3.0;  // ... for its orientation (a palm grip is soft in
                                             // rotation; two stiff grips would fight each other)
  double grasp_damping_ratio = 0.7;
  double grasp_max_force_n = 300.0;          // grip force beyond which the object slips out
  double grasp_max_torque_nm = 30.0;         // grip torque beyond which the object slips out
  // wrist force/torque sensor noise (white, Gaussian)
  double sensor_noise_force_n = 0.05;
  double sensor_noise_torque_nm = 0.002;
  uint64_t seed = 1;
};

// The Bullet backend's config from its section (`bullet:`) and the world; every key of `section`
// must be known. Throws ConfigError naming file, key and value.
RemoteSimConfig LoadRemoteSimConfig(const ConfigNode& section, const RemoteWorld& world);
// A config/remote_sim.yaml-style file's world and `bullet:` section (the file's other keys are not
// read: tests and benchmarks). Throws ConfigError.
RemoteSimConfig LoadRemoteSimConfig(const std::string& path);

// The Bullet implementation of RemoteRobot (remote_robot.hpp).
class RemoteSim : public RemoteRobot {
 public:
  explicit RemoteSim(const RemoteSimConfig& config);
  ~RemoteSim() override;
  RemoteSim(const RemoteSim&) = delete;
  RemoteSim& operator=(const RemoteSim&) = delete;

  void CommandArm(Side side, const ArmCommand& command) override;
  void StopArm(Side side) override;
  void CommandBase(const PlanarVelocity& v_W) override;
  void StopBase() override;
  // Advances the world by time_step_s.
  void Step() override;

  double time() const override;
  double period_s() const override;
  const RemoteRobotModel& model() const override;
  const ArmState& arm(Side side) const override;
  const BaseState& base() const override;
  const std::vector<ObjectState>& objects() const override;  // dynamic objects, scene order
  int64_t slip_events() const override;
  int FindObject(const std::string& name) const;       // -1 if absent
  const RemoteSimConfig& config() const;
  int64_t grasp_events() const;  // grasps engaged since start
  // Contact points between the robot's links (hands included) and anything, this step (for
  // benchmarks and diagnostics; walks the contact manifolds).
  int robot_contact_points() const;

  // What the last Step() cost and solved (diagnostics and benchmarks).
  struct StepStats {
    double cpu_s = 0;              // CPU time of this thread in Step() (not wall time)
    int solver_iterations = 0;     // sequential-impulse iterations, summed over the islands
    double residual = 0;           // squared residual of the last iteration
    int joint_rows = 0;            // constraint rows of the joint motors and limits
    int contact_rows = 0;          // normal contact rows
    int friction_rows = 0;         // friction rows
    int contact_points = 0;        // points in all contact manifolds
  };
  const StepStats& last_step() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The `bullet` entry of tp-remote-sim's backend table: a RemoteSim from its section and the world.
std::unique_ptr<RemoteRobot> MakeBulletRobot(const ConfigNode& section, const RemoteWorld& world);

}  // namespace tp::remote
