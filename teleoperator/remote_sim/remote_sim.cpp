#include "teleoperator/remote_sim/remote_sim.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <spdlog/spdlog.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <random>

#include "common/geometry/geometry.hpp"

namespace tp::remote {
namespace {

static_assert(sizeof(btScalar) == sizeof(double), "tp_remote_sim needs double-precision Bullet");

constexpr int kBaseLinks = 3;  // prismatic x, prismatic y, revolute yaw (the chassis)
constexpr int kChassisLink = 2;
constexpr int kNumLinks = kBaseLinks + 2 * kArmDofs;
constexpr int kRobotGroup = 1 << 1;
constexpr int kEnvironmentGroup = 1 << 0;
constexpr int kAllGroups = -1;

int ArmLink(Side s, int joint) { return kBaseLinks + kArmDofs * Index(s) + joint; }

btVector3 BtVec(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d ToEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
btMatrix3x3 BtMat(const Eigen::Matrix3d& R) {
  return btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
}
Eigen::Matrix3d ToEigen(const btMatrix3x3& R) {
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = R[i][j];
  return out;
}
btTransform BtPose(const Eigen::Isometry3d& X) {
  return btTransform(BtMat(X.linear()), BtVec(X.translation()));
}
Eigen::Isometry3d ToEigen(const btTransform& X) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = ToEigen(X.getBasis());
  out.translation() = ToEigen(X.getOrigin());
  return out;
}

btVector3 BoxInertia(double m, double x, double y, double z) {
  return btVector3(m / 12 * (y * y + z * z), m / 12 * (x * x + z * z), m / 12 * (x * x + y * y));
}
btVector3 SphereInertia(double m, double r) { return btVector3(1, 1, 1) * (0.4 * m * r * r); }

// A mesh whose vertices are the corners of their bounding box in the body frame (a box, the
// carried one and the crate) as Bullet's box primitive: box-box and box-link contacts go through
// the box-box detector instead of GJK on a hull, with the same geometry (the hull inflated by the
// margin). nullptr: not a box (or box_primitives off).
std::unique_ptr<btConvexShape> BoxPrimitive(const Mesh& mesh, const Eigen::Isometry3d& X_BO,
                                            const RemoteSimConfig& cfg) {
  if (!cfg.box_primitives || mesh.vertices.empty()) return nullptr;
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(X_BO * v);
  const Eigen::Vector3d half = 0.5 * box.sizes();
  if (half.minCoeff() < 1e-3 || box.center().norm() > 1e-6 * half.norm()) return nullptr;
  for (const auto& v : mesh.vertices) {
    const Eigen::Vector3d p = (X_BO * v).cwiseAbs();
    if ((p - half).cwiseAbs().maxCoeff() > 1e-6 * half.norm()) return nullptr;  // not a corner
  }
  // btBoxShape holds its margin inside its half extents: half + margin is the hull inflated by it.
  auto shape = std::make_unique<btBoxShape>(BtVec(half + Eigen::Vector3d::Constant(cfg.dynamic_margin_m)));
  shape->setMargin(cfg.dynamic_margin_m);
  return shape;
}

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The multibody solver, counting what it solves: iterations (over all islands of a step), the
// last iteration's residual and the rows of the joint constraints, contacts and friction.
class CountingSolver : public btMultiBodyConstraintSolver {
 public:
  void Reset(RemoteSim::StepStats* stats) {
    stats_ = stats;
    stats_->solver_iterations = stats_->joint_rows = stats_->contact_rows = stats_->friction_rows = 0;
  }

 protected:
  btScalar solveSingleIteration(int iteration, btCollisionObject** bodies, int num_bodies,
                                btPersistentManifold** manifolds, int num_manifolds,
                                btTypedConstraint** constraints, int num_constraints,
                                const btContactSolverInfo& info, btIDebugDraw* draw) override {
    const btScalar r = btMultiBodyConstraintSolver::solveSingleIteration(
        iteration, bodies, num_bodies, manifolds, num_manifolds, constraints, num_constraints, info, draw);
    if (!stats_) return r;
    if (iteration == 0) {
      stats_->joint_rows += m_multiBodyNonContactConstraints.size();
      stats_->contact_rows += m_multiBodyNormalContactConstraints.size() + m_tmpSolverContactConstraintPool.size();
      stats_->friction_rows +=
          m_multiBodyFrictionContactConstraints.size() + m_tmpSolverContactFrictionConstraintPool.size();
    }
    ++stats_->solver_iterations;
    stats_->residual = r;
    return r;
  }

 private:
  RemoteSim::StepStats* stats_ = nullptr;
};

// Sums of StepStats over profile_log_s of simulated time, logged at its end.
struct StepProfile {
  int steps = 0;
  double cpu_s = 0, cpu_max_s = 0;
  int64_t iterations = 0;
  int max_iterations = 0, max_rows = 0, max_points = 0;
  double wall_start_s = -1;

  void Add(const RemoteSim::StepStats& s) {
    ++steps;
    cpu_s += s.cpu_s;
    cpu_max_s = std::max(cpu_max_s, s.cpu_s);
    iterations += s.solver_iterations;
    max_iterations = std::max(max_iterations, s.solver_iterations);
    max_rows = std::max(max_rows, s.joint_rows + s.contact_rows + s.friction_rows);
    max_points = std::max(max_points, s.contact_points);
  }
  // Logs one line for the steps since the last and starts over.
  void Log(double t, double dt) {
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    const double elapsed_s = wall_start_s < 0 ? 0.0 : wall_s - wall_start_s;
    spdlog::info("tp-remote-sim: physics t={:.0f}s {} steps: cpu {:.0f} us/step (max {:.0f}), {:.2f} of "
                 "the simulated time, wall {:.2f}x real time, iterations {:.1f}/step (max {}), rows "
                 "max {}, contact points max {}",
                 t, steps, 1e6 * cpu_s / std::max(steps, 1), 1e6 * cpu_max_s, cpu_s / (steps * dt),
                 elapsed_s > 0 ? steps * dt / elapsed_s : 0.0,
                 static_cast<double>(iterations) / std::max(steps, 1), max_iterations, max_rows, max_points);
    *this = StepProfile{};
    wall_start_s = wall_s;
  }
};

void LoadPhysics(const ConfigNode& physics, RemoteSimConfig* c) {
  c->time_step_s = physics.Get("time_step_s", c->time_step_s, Range{1e-4, 0.01});
  c->solver_iterations = physics.Get("solver_iterations", c->solver_iterations, Range{1, 1000});
  c->solver_residual_threshold =
      physics.Get("solver_residual_threshold", c->solver_residual_threshold, Range{0.0, 1e-3});
  c->gravity_mps2 = physics.Get("gravity_mps2", c->gravity_mps2, Range{0.0, 20.0});
  c->dynamic_margin_m = physics.Get("dynamic_margin_m", c->dynamic_margin_m, Range{0.0, 0.05});
  c->static_margin_m = physics.Get("static_margin_m", c->static_margin_m, Range{0.0, 0.05});
  c->box_primitives = physics.Get<bool>("box_primitives", c->box_primitives);
  c->profile_log_s = physics.Get("profile_log_s", c->profile_log_s, Range{0.0, 3600.0});
}

void LoadGrasp(const ConfigNode& grasp, RemoteSimConfig* c) {
  c->engage_grip = grasp.Get("engage_grip", c->engage_grip, Range{0.01, 1.0});
  c->release_grip = grasp.Get("release_grip", c->release_grip, Range{0.0, c->engage_grip});
  c->grasp_contact_tolerance_m =
      grasp.Get("contact_tolerance_m", c->grasp_contact_tolerance_m, Range{0.0, 0.05});
  c->grasp_bandwidth_hz = grasp.Get("bandwidth_hz", c->grasp_bandwidth_hz, Range{0.5, 0.1 / c->time_step_s});
  c->grasp_rotation_bandwidth_hz = grasp.Get("rotation_bandwidth_hz", c->grasp_rotation_bandwidth_hz,
                                             Range{0.1, 0.1 / c->time_step_s});
  c->grasp_damping_ratio = grasp.Get("damping_ratio", c->grasp_damping_ratio, Range{0.0, 2.0});
  c->grasp_max_force_n = grasp.Get("max_force_n", c->grasp_max_force_n, Range{1.0, 1e5});
  c->grasp_max_torque_nm = grasp.Get("max_torque_nm", c->grasp_max_torque_nm, Range{0.1, 1e4});
}

}  // namespace

RemoteSimConfig LoadRemoteSimConfig(const ConfigNode& section, const RemoteWorld& world) {
  RemoteSimConfig c;
  c.file = world.file;
  c.robot = world.robot;
  c.scene = world.scene;
  c.initial_x = world.initial_x;
  c.initial_y = world.initial_y;
  c.initial_psi = world.initial_psi;
  LoadPhysics(section.Child("physics"), &c);
  const ConfigNode arms = section.Child("arms");
  c.motor_time_constant_s =
      arms.Get("motor_time_constant_s", c.motor_time_constant_s, Range{c.time_step_s, 1.0});
  LoadGrasp(section.Child("grasp"), &c);
  const ConfigNode sensor = section.Child("wrist_sensor");
  c.sensor_noise_force_n = sensor.Get("noise_force_n", c.sensor_noise_force_n, Range{0.0, 100.0});
  c.sensor_noise_torque_nm = sensor.Get("noise_torque_nm", c.sensor_noise_torque_nm, Range{0.0, 10.0});
  c.seed = static_cast<uint64_t>(sensor.Get<int64_t>("seed", 1, Range{0, 9.0e15}));
  section.CheckAllKeysUsed();
  return c;
}

RemoteSimConfig LoadRemoteSimConfig(const std::string& path) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  return LoadRemoteSimConfig(root.Child("bullet"), LoadRemoteWorld(root));
}

std::unique_ptr<RemoteRobot> MakeBulletRobot(const ConfigNode& section, const RemoteWorld& world) {
  return std::make_unique<RemoteSim>(LoadRemoteSimConfig(section, world));
}

struct RemoteSim::Impl {
  struct Dynamic {
    int scene_index = -1;
    std::unique_ptr<btRigidBody> body;
    Eigen::Isometry3d X_BO = Eigen::Isometry3d::Identity();  // mesh frame in the body (COM) frame
    double k = 0, d = 0, k_rot = 0, d_rot = 0;  // grip gains for this object (per hand)
  };
  struct Arm {
    ArmVector q_ref = ArmVector::Zero(), v_ref = ArmVector::Zero();
    ArmVector q_target = ArmVector::Zero(), v_target = ArmVector::Zero();
    bool stop = true;
    double grip = 0.0;
    btMultiBodyLinkCollider* hand = nullptr;
    btVector3 pivot_in_object{0, 0, 0};       // grasped point of the object, in its body frame
    btQuaternion R_BH{0, 0, 0, 1};            // hand orientation in the body frame at the grasp
    btVector3 e_prev{0, 0, 0}, r_prev{0, 0, 0};  // grip errors of the previous step
  };

  explicit Impl(const RemoteSimConfig& config);
  ~Impl();
  void BuildEnvironment();
  void AddStatic(const SceneObject& o);
  void AddDynamic(int scene_index, const SceneObject& o);
  void BuildRobot();
  void SetupLinks();
  void SetInitialConfiguration();
  btMultiBodyLinkCollider* AddCollider(int link, btCollisionShape* shape, double friction);
  void AddChassisCollider();
  void AddArmColliders();
  void AddGhostColliders();
  void AddDrives();
  void ReserveGraspIgnores();
  void ApplyGrip(Side s);
  void Sense();
  void UpdateGrasp(Side s, int touching);
  void UpdateState();

  RemoteSimConfig cfg;
  // Bullet world; everything added to it is removed in ~Impl before the world goes.
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  CountingSolver solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btTriangleMesh>> triangle_meshes;
  std::vector<std::unique_ptr<btRigidBody>> statics;
  std::vector<Dynamic> dynamics;
  std::unique_ptr<btMultiBody> robot;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> limits;
  std::unique_ptr<btMultiBodyJointMotor> motors[kNumLinks];
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;

  Arm arms[2];
  ArmState arm_state[2];
  PlanarVelocity base_target;
  bool base_stop = true;
  BaseState base_state;
  std::vector<ObjectState> objects;
  double t = 0;
  double motor_kp = 0.1;
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
  int64_t grasp_events = 0, slip_events = 0;
  RemoteSim::StepStats step_stats;
  StepProfile profile;
};

RemoteSim::Impl::Impl(const RemoteSimConfig& config) : cfg(config), rng(config.seed) {
  world = std::make_unique<btMultiBodyDynamicsWorld>(&dispatcher, &broadphase, &solver,
                                                     &collision_config);
  // A hand (sphere) on a box primitive goes through GJK with the margins, as on a hull: a hand
  // within the grasp tolerance of a box's side is touching it (the sphere-box detector would
  // report contacts only within 1 mm), so grasping is the same with either shape.
  btCollisionAlgorithmCreateFunc* convex =
      collision_config.getCollisionAlgorithmCreateFunc(CONVEX_HULL_SHAPE_PROXYTYPE, CONVEX_HULL_SHAPE_PROXYTYPE);
  dispatcher.registerCollisionCreateFunc(SPHERE_SHAPE_PROXYTYPE, BOX_SHAPE_PROXYTYPE, convex);
  dispatcher.registerCollisionCreateFunc(BOX_SHAPE_PROXYTYPE, SPHERE_SHAPE_PROXYTYPE, convex);
  world->setGravity(btVector3(0, 0, -cfg.gravity_mps2));
  world->getSolverInfo().m_numIterations = cfg.solver_iterations;
  world->getSolverInfo().m_leastSquaresResidualThreshold = cfg.solver_residual_threshold;
  motor_kp = cfg.time_step_s / cfg.motor_time_constant_s;
  solver.Reset(&step_stats);
  BuildEnvironment();
  BuildRobot();
  UpdateState();
}

RemoteSim::Impl::~Impl() {
  for (auto& m : motors) world->removeMultiBodyConstraint(m.get());
  for (auto& l : limits) world->removeMultiBodyConstraint(l.get());
  for (auto& c : colliders) world->removeCollisionObject(c.get());
  world->removeMultiBody(robot.get());
  for (auto& d : dynamics) world->removeRigidBody(d.body.get());
  for (auto& s : statics) world->removeRigidBody(s.get());
  world.reset();
}

void RemoteSim::Impl::BuildEnvironment() {
  for (size_t i = 0; i < cfg.scene.objects.size(); ++i) {
    const SceneObject& o = cfg.scene.objects[i];
    if (o.type == SceneObjectType::kStatic) AddStatic(o);
    if (o.type == SceneObjectType::kDynamic) AddDynamic(static_cast<int>(i), o);
  }
}

// A static object: its triangle mesh, exact (static_margin_m).
void RemoteSim::Impl::AddStatic(const SceneObject& o) {
  auto mesh = std::make_unique<btTriangleMesh>();
  for (const auto& t : o.mesh.triangles)
    mesh->addTriangle(BtVec(o.mesh.vertices[t[0]]), BtVec(o.mesh.vertices[t[1]]),
                      BtVec(o.mesh.vertices[t[2]]));
  auto shape = std::make_unique<btBvhTriangleMeshShape>(mesh.get(), true);
  shape->setMargin(cfg.static_margin_m);
  btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, shape.get());
  info.m_friction = o.friction;
  info.m_restitution = o.restitution;
  auto body = std::make_unique<btRigidBody>(info);
  body->setWorldTransform(BtPose(o.X_WO));
  world->addRigidBody(body.get(), kEnvironmentGroup, kAllGroups);
  triangle_meshes.push_back(std::move(mesh));
  shapes.push_back(std::move(shape));
  statics.push_back(std::move(body));
}

// A dynamic object: a convex hull (or box primitive) in the principal frame of the mesh's
// inertia (uniform density), and the gains a hand grips it with.
void RemoteSim::Impl::AddDynamic(int scene_index, const SceneObject& o) {
  const MassProperties mp = ComputeMassProperties(o.mesh);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(mp.inertia);
  Eigen::Matrix3d R = eig.eigenvectors();
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  const double density = o.mass_kg / mp.volume;
  Dynamic d;
  d.scene_index = scene_index;
  Eigen::Isometry3d X_OB = Eigen::Isometry3d::Identity();
  X_OB.linear() = R;
  X_OB.translation() = mp.com;
  d.X_BO = X_OB.inverse();
  std::unique_ptr<btConvexShape> hull = BoxPrimitive(o.mesh, d.X_BO, cfg);
  if (!hull) {
    auto points = std::make_unique<btConvexHullShape>();
    for (const auto& v : o.mesh.vertices) points->addPoint(BtVec(d.X_BO * v), false);
    points->recalcLocalAabb();
    points->setMargin(cfg.dynamic_margin_m);
    hull = std::move(points);
  }
  const Eigen::Vector3d I = density * eig.eigenvalues();
  btRigidBody::btRigidBodyConstructionInfo info(o.mass_kg, nullptr, hull.get(), BtVec(I));
  info.m_friction = o.friction;
  info.m_restitution = o.restitution;
  d.body = std::make_unique<btRigidBody>(info);
  d.body->setWorldTransform(BtPose(o.X_WO * X_OB));
  d.body->setActivationState(DISABLE_DEACTIVATION);
  d.body->setUserIndex(static_cast<int>(dynamics.size()));
  // Grip gains: each hand alone holds the object with the configured natural frequency.
  const double w = 2 * M_PI * cfg.grasp_bandwidth_hz, zeta = cfg.grasp_damping_ratio;
  d.k = o.mass_kg * w * w;
  d.d = 2 * zeta * o.mass_kg * w;
  const double w_rot = 2 * M_PI * cfg.grasp_rotation_bandwidth_hz;
  d.k_rot = I.minCoeff() * w_rot * w_rot;
  d.d_rot = 2 * zeta * I.minCoeff() * w_rot;
  world->addRigidBody(d.body.get(), kEnvironmentGroup, kAllGroups);
  shapes.push_back(std::move(hull));
  objects.push_back(ObjectState{o.name, o.X_WO});
  dynamics.push_back(std::move(d));
}

// The robot as one multibody tree (header comment): its links and joints, where it starts, its
// collision shapes, its drives, and room for the grasps.
void RemoteSim::Impl::BuildRobot() {
  SetupLinks();
  SetInitialConfiguration();
  AddChassisCollider();
  AddArmColliders();
  AddGhostColliders();
  robot->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
  AddDrives();
  ReserveGraspIgnores();
}

void RemoteSim::Impl::SetupLinks() {
  const RemoteRobotModel& m = cfg.robot;
  robot = std::make_unique<btMultiBody>(kNumLinks, 0.0, btVector3(0, 0, 0), true, false);
  robot->setBaseWorldTransform(btTransform::getIdentity());
  const btQuaternion id = btQuaternion::getIdentity();
  const btVector3 zero(0, 0, 0), ex(1, 0, 0), ey(0, 1, 0), ez(0, 0, 1);

  // Base: two carriages (1 kg each, part of the drive) and the chassis on the yaw joint.
  const double chassis_h = m.base_top - m.base_clearance;
  const double z_com = 0.5 * (m.base_top + m.base_clearance);
  robot->setupPrismatic(0, 1.0, btVector3(0.1, 0.1, 0.1), -1, id, ex, zero, zero, true);
  robot->setupPrismatic(1, 1.0, btVector3(0.1, 0.1, 0.1), 0, id, ey, zero, zero, true);
  robot->setupRevolute(kChassisLink, m.base_mass,
                       BoxInertia(m.base_mass, m.base_length, m.base_width, chassis_h), 1, id, ez,
                       zero, btVector3(0, 0, z_com), true);

  // Arms (see arm_kinematics.hpp): carriage on the linear axis at the SCARA plane, links 2 and 3,
  // the vertical wrist link down to H, two massive wrist links, the hand.
  for (Side s : kSides) {
    const ArmKinematics& k = m.kinematics(s);
    const ArmVector& mass = m.link_mass;
    const int o = ArmLink(s, 0);
    const Eigen::Vector3d p_BA = m.X_BA(s).translation();
    const btVector3 carriage = BtVec(p_BA + Eigen::Vector3d(0, 0, k.wrist_drop - z_com));
    const double w = 0.06;  // link cross-section [m]
    robot->setupPrismatic(o, mass[0], BoxInertia(mass[0], 0.12, 0.12, 0.12), kChassisLink, id, ez,
                          carriage, zero, true);
    robot->setupRevolute(o + 1, mass[1], BoxInertia(mass[1], k.l2, w, w), o, id, ez, zero,
                         btVector3(0.5 * k.l2, 0, 0), true);
    robot->setupRevolute(o + 2, mass[2], BoxInertia(mass[2], k.l3, w, w), o + 1, id, ez,
                         btVector3(0.5 * k.l2, 0, 0), btVector3(0.5 * k.l3, 0, 0), true);
    robot->setupRevolute(o + 3, mass[3], BoxInertia(mass[3], 0.04, 0.04, std::max(k.wrist_drop, 0.04)),
                         o + 2, id, ez, btVector3(0.5 * k.l3, 0, 0),
                         btVector3(0, 0, -0.5 * k.wrist_drop), true);
    robot->setupRevolute(o + 4, mass[4], SphereInertia(mass[4], 0.04), o + 3, id, ey,
                         btVector3(0, 0, -0.5 * k.wrist_drop), zero, true);
    robot->setupRevolute(o + 5, mass[5], SphereInertia(mass[5], 0.04), o + 4, id, ez, zero, zero, true);
    robot->setupRevolute(o + 6, mass[6], SphereInertia(mass[6], m.hand_radius), o + 5, id, ex, zero,
                         zero, true);
  }
  robot->finalizeMultiDof();
  robot->setLinearDamping(0.0);
  robot->setAngularDamping(0.0);
  robot->setHasSelfCollision(false);
  robot->setCanSleep(false);
  world->addMultiBody(robot.get());
}

// The base at its initial pose, the arms at home (their references too).
void RemoteSim::Impl::SetInitialConfiguration() {
  robot->setJointPos(0, cfg.initial_x);
  robot->setJointPos(1, cfg.initial_y);
  robot->setJointPos(kChassisLink, cfg.initial_psi);
  for (Side s : kSides) {
    const ArmVector home = cfg.robot.HomeConfiguration(s);
    for (int j = 0; j < kArmDofs; ++j) robot->setJointPos(ArmLink(s, j), home[j]);
    Arm& a = arms[Index(s)];
    a.q_ref = a.q_target = home;
  }
  robot->forwardKinematics(scratch_q, scratch_m);
}

btMultiBodyLinkCollider* RemoteSim::Impl::AddCollider(int link, btCollisionShape* shape, double friction) {
  auto col = std::make_unique<btMultiBodyLinkCollider>(robot.get(), link);
  col->setCollisionShape(shape);
  col->setFriction(friction);
  robot->getLink(link).m_collider = col.get();
  world->addCollisionObject(col.get(), kRobotGroup, kAllGroups);
  colliders.push_back(std::move(col));
  return colliders.back().get();
}

// Chassis with the two linear-axis columns.
void RemoteSim::Impl::AddChassisCollider() {
  const RemoteRobotModel& m = cfg.robot;
  const double chassis_h = m.base_top - m.base_clearance;
  const double z_com = 0.5 * (m.base_top + m.base_clearance);
  auto chassis = std::make_unique<btCompoundShape>();
  auto body_box = std::make_unique<btBoxShape>(
      btVector3(0.5 * m.base_length, 0.5 * m.base_width, 0.5 * chassis_h));
  chassis->addChildShape(btTransform::getIdentity(), body_box.get());
  const double column_top = m.mount_height + m.kinematics(Side::kLeft).wrist_drop +
                            m.kinematics(Side::kLeft).q_max[0] + 0.05;
  auto column = std::make_unique<btBoxShape>(btVector3(0.04, 0.04, 0.5 * (column_top - m.base_top)));
  for (Side s : kSides) {
    const Eigen::Vector3d p = m.X_BA(s).translation();
    chassis->addChildShape(
        btTransform(btMatrix3x3::getIdentity(),
                    btVector3(p.x(), p.y(), 0.5 * (column_top + m.base_top) - z_com)),
        column.get());
  }
  AddCollider(kChassisLink, chassis.get(), 0.5);
  shapes.push_back(std::move(body_box));
  shapes.push_back(std::move(column));
  shapes.push_back(std::move(chassis));
}

// Links 2 and 3 as boxes, the hand as a compliant sphere.
void RemoteSim::Impl::AddArmColliders() {
  const RemoteRobotModel& m = cfg.robot;
  for (Side s : kSides) {
    const ArmKinematics& k = m.kinematics(s);
    auto l2 = std::make_unique<btBoxShape>(btVector3(0.5 * k.l2, 0.03, 0.025));
    auto l3 = std::make_unique<btBoxShape>(btVector3(0.5 * k.l3, 0.03, 0.025));
    AddCollider(ArmLink(s, 1), l2.get(), 0.5);
    AddCollider(ArmLink(s, 2), l3.get(), 0.5);
    auto hand = std::make_unique<btSphereShape>(m.hand_radius);
    Arm& a = arms[Index(s)];
    a.hand = AddCollider(ArmLink(s, 6), hand.get(), m.hand_friction);
    a.hand->setContactStiffnessAndDamping(m.hand_contact_stiffness, m.hand_contact_damping);
    shapes.push_back(std::move(l2));
    shapes.push_back(std::move(l3));
    shapes.push_back(std::move(hand));
  }
}

// Links without geometry get a collider that collides with nothing: Bullet files a joint motor
// under its link collider's simulation island and skips it when there is none.
void RemoteSim::Impl::AddGhostColliders() {
  auto ghost = std::make_unique<btSphereShape>(0.01);
  for (int link = 0; link < kNumLinks; ++link) {
    if (robot->getLink(link).m_collider) continue;
    auto col = std::make_unique<btMultiBodyLinkCollider>(robot.get(), link);
    col->setCollisionShape(ghost.get());
    robot->getLink(link).m_collider = col.get();
    world->addCollisionObject(col.get(), 0, 0);
    colliders.push_back(std::move(col));
  }
  shapes.push_back(std::move(ghost));
}

// Drives: velocity-controlled base, position-controlled arm joints, all force limited; the arms'
// joint limits.
void RemoteSim::Impl::AddDrives() {
  const RemoteRobotModel& m = cfg.robot;
  const double dt = cfg.time_step_s;
  for (int link = 0; link < kNumLinks; ++link) {
    double effort = link < 2 ? m.base_max_force : m.base_max_torque;
    if (link >= kBaseLinks) effort = m.max_effort[(link - kBaseLinks) % kArmDofs];
    motors[link] = std::make_unique<btMultiBodyJointMotor>(robot.get(), link, 0.0, effort * dt);
    motors[link]->setErp(1.0);
    if (link < kBaseLinks) {
      motors[link]->setPositionTarget(0.0, 0.0);
      motors[link]->setVelocityTarget(0.0, 1.0);
    } else {
      motors[link]->setPositionTarget(robot->getJointPos(link), motor_kp);
      motors[link]->setVelocityTarget(0.0, 1.0);
    }
    motors[link]->finalizeMultiDof();
    world->addMultiBodyConstraint(motors[link].get());
  }
  for (Side s : kSides) {
    const ArmKinematics& k = m.kinematics(s);
    for (int j = 0; j < kArmDofs; ++j) {
      auto lim = std::make_unique<btMultiBodyJointLimitConstraint>(robot.get(), ArmLink(s, j),
                                                                   k.q_min[j], k.q_max[j]);
      lim->finalizeMultiDof();
      world->addMultiBodyConstraint(lim.get());
      limits.push_back(std::move(lim));
    }
  }
}

// The collision-ignore lists a grasp uses get room for both hands on every object now, so that
// engaging a grasp does not allocate.
void RemoteSim::Impl::ReserveGraspIgnores() {
  for (auto& d : dynamics) {
    for (Arm& a : arms) d.body->setIgnoreCollisionCheck(a.hand, true);
    for (Arm& a : arms) d.body->setIgnoreCollisionCheck(a.hand, false);
  }
}

void RemoteSim::Impl::Sense() {
  const double dt = cfg.time_step_s;
  const int num_manifolds = dispatcher.getNumManifolds();
  for (Side s : kSides) {
    Arm& a = arms[Index(s)];
    ArmState& st = arm_state[Index(s)];
    const btVector3 p_H = a.hand->getWorldTransform().getOrigin();
    btVector3 f(0, 0, 0), tau(0, 0, 0);  // on the hand, from the environment
    int touching = -1;
    st.contact_points = 0;
    for (int i = 0; i < num_manifolds; ++i) {
      const btPersistentManifold* man = dispatcher.getManifoldByIndexInternal(i);
      const bool hand_is_a = man->getBody0() == a.hand;
      if (!hand_is_a && man->getBody1() != a.hand) continue;
      const btCollisionObject* other = hand_is_a ? man->getBody1() : man->getBody0();
      const double sign = hand_is_a ? 1.0 : -1.0;
      for (int p = 0; p < man->getNumContacts(); ++p) {
        const btManifoldPoint& pt = man->getContactPoint(p);
        // The solver applies +impulse along the normal and the friction directions to body A.
        const btVector3 J = pt.m_normalWorldOnB * pt.getAppliedImpulse() +
                            pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                            pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2;
        const btVector3 force = sign * J / dt;
        const btVector3 at = hand_is_a ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB();
        f += force;
        tau += (at - p_H).cross(force);
        if (pt.getDistance() <= cfg.grasp_contact_tolerance_m) {
          ++st.contact_points;
          const btRigidBody* body = btRigidBody::upcast(other);
          if (body && body->getInvMass() > 0) touching = body->getUserIndex();
        }
      }
    }
    if (st.grasped >= 0) {  // the grip wrench applied during this step (on the hand: minus it)
      f -= btVector3(st.grip_wrench_W[0], st.grip_wrench_W[1], st.grip_wrench_W[2]);
      tau -= btVector3(st.grip_wrench_W[3], st.grip_wrench_W[4], st.grip_wrench_W[5]);
    }
    Wrench w;
    w << -ToEigen(f), -ToEigen(tau);  // what the hand exerts on the environment
    if (cfg.sensor_noise_force_n > 0 || cfg.sensor_noise_torque_nm > 0) {
      for (int i = 0; i < 3; ++i) w[i] += cfg.sensor_noise_force_n * normal(rng);
      for (int i = 3; i < 6; ++i) w[i] += cfg.sensor_noise_torque_nm * normal(rng);
    }
    st.wrench_W = w;
    UpdateGrasp(s, touching);
  }
}

void RemoteSim::Impl::ApplyGrip(Side s) {
  Arm& a = arms[Index(s)];
  ArmState& st = arm_state[Index(s)];
  if (st.grasped < 0) return;
  const Dynamic& d = dynamics[st.grasped];
  const double dt = cfg.time_step_s;
  const btTransform X_WB = d.body->getCenterOfMassTransform();
  const btTransform X_WH = a.hand->getWorldTransform();
  // Translation: the grasped point of the object is pulled to the hand point.
  const btVector3 p_pivot = X_WB * a.pivot_in_object;
  const btVector3 e = p_pivot - X_WH.getOrigin();
  const btVector3 f_obj = -(d.k * e + d.d * (e - a.e_prev) / dt);
  // Rotation: the object turns so the hand keeps the orientation it had in it at the grasp.
  const btQuaternion q_err = (X_WB.getRotation() * a.R_BH) * X_WH.getRotation().inverse();
  btVector3 r = q_err.getAxis() * q_err.getAngle();  // hand-desired relative to hand, in W'
  if (q_err.getAngle() > M_PI) r = q_err.getAxis() * (q_err.getAngle() - 2 * M_PI);
  const btVector3 t_obj = -(d.k_rot * r + d.d_rot * (r - a.r_prev) / dt);
  a.e_prev = e;
  a.r_prev = r;
  d.body->applyForce(f_obj, p_pivot - X_WB.getOrigin());
  d.body->applyTorque(t_obj);
  const int hand_link = ArmLink(s, 6);
  robot->addLinkForce(hand_link, -f_obj);
  robot->addLinkTorque(hand_link, -t_obj);
  st.grip_wrench_W << ToEigen(f_obj), ToEigen(t_obj);
}

void RemoteSim::Impl::UpdateGrasp(Side s, int touching) {
  Arm& a = arms[Index(s)];
  ArmState& st = arm_state[Index(s)];
  if (st.grasped >= 0) {
    btRigidBody* body = dynamics[st.grasped].body.get();
    const bool slipped = st.grip_wrench_W.head<3>().norm() > cfg.grasp_max_force_n ||
                         st.grip_wrench_W.tail<3>().norm() > cfg.grasp_max_torque_nm;
    if (a.grip < cfg.release_grip || slipped) {
      body->setIgnoreCollisionCheck(a.hand, false);
      if (slipped) st.slip_wrench_W = st.grip_wrench_W;
      st.grasped = -1;
      st.grip_wrench_W.setZero();
      if (slipped) ++slip_events;
    }
    return;
  }
  if (a.grip < cfg.engage_grip || touching < 0) return;
  btRigidBody* body = dynamics[touching].body.get();
  const btTransform X_WB = body->getCenterOfMassTransform();
  const btTransform X_WH = a.hand->getWorldTransform();
  a.pivot_in_object = X_WB.inverse() * X_WH.getOrigin();
  a.R_BH = X_WB.getRotation().inverse() * X_WH.getRotation();
  a.e_prev = btVector3(0, 0, 0);
  a.r_prev = btVector3(0, 0, 0);
  // While held, the grip is the contact: the hand-object contact (whose friction would fight the
  // grip) is switched off and its points dropped.
  body->setIgnoreCollisionCheck(a.hand, true);
  const int num_manifolds = dispatcher.getNumManifolds();
  for (int i = 0; i < num_manifolds; ++i) {
    btPersistentManifold* man = dispatcher.getManifoldByIndexInternal(i);
    if ((man->getBody0() == a.hand && man->getBody1() == body) ||
        (man->getBody1() == a.hand && man->getBody0() == body))
      man->clearManifold();
  }
  st.grasped = touching;
  ++grasp_events;
}

void RemoteSim::Impl::UpdateState() {
  base_state.x = robot->getJointPos(0);
  base_state.y = robot->getJointPos(1);
  base_state.psi = WrapAngle(robot->getJointPos(kChassisLink));
  base_state.vx = robot->getJointVel(0);
  base_state.vy = robot->getJointVel(1);
  base_state.psi_dot = robot->getJointVel(kChassisLink);
  base_state.stopping = base_stop;
  for (Side s : kSides) {
    ArmState& st = arm_state[Index(s)];
    const Arm& a = arms[Index(s)];
    for (int j = 0; j < kArmDofs; ++j) {
      st.q[j] = robot->getJointPos(ArmLink(s, j));
      st.qd[j] = robot->getJointVel(ArmLink(s, j));
    }
    st.q_ref = a.q_ref;
    st.qd_ref = a.v_ref;
    st.X_WH = ToEigen(a.hand->getWorldTransform());
    st.grip = a.grip;
    st.stopping = a.stop;
  }
  for (size_t i = 0; i < dynamics.size(); ++i)
    objects[i].X_WO = ToEigen(dynamics[i].body->getCenterOfMassTransform()) * dynamics[i].X_BO;
}

RemoteSim::RemoteSim(const RemoteSimConfig& config) : impl_(std::make_unique<Impl>(config)) {}
RemoteSim::~RemoteSim() = default;

void RemoteSim::CommandArm(Side side, const ArmCommand& c) {
  Impl::Arm& a = impl_->arms[Index(side)];
  if (!c.q.allFinite() || !c.qd.allFinite() || !std::isfinite(c.grip)) {
    a.stop = true;
    return;
  }
  const ArmKinematics& k = impl_->cfg.robot.kinematics(side);
  a.q_target = c.q.cwiseMax(k.q_min).cwiseMin(k.q_max);
  a.v_target = c.qd;
  a.grip = std::clamp(c.grip, 0.0, 1.0);
  a.stop = false;
}

void RemoteSim::StopArm(Side side) { impl_->arms[Index(side)].stop = true; }

void RemoteSim::CommandBase(const PlanarVelocity& v) {
  if (!std::isfinite(v.vx) || !std::isfinite(v.vy) || !std::isfinite(v.psi_dot)) {
    impl_->base_stop = true;
    return;
  }
  impl_->base_target = v;
  impl_->base_stop = false;
}

void RemoteSim::StopBase() { impl_->base_stop = true; }

void RemoteSim::Step() {
  Impl& s = *impl_;
  const double cpu_start_s = ThreadCpuSeconds();
  s.solver.Reset(&s.step_stats);
  const double dt = s.cfg.time_step_s;
  const RemoteRobotModel& m = s.cfg.robot;
  BaseState& b = s.base_state;
  b.v_ref = LimitPlanarVelocity(s.base_stop ? PlanarVelocity{} : s.base_target, b.v_ref,
                                m.base_limits, dt);
  s.motors[0]->setVelocityTarget(b.v_ref.vx, 1.0);
  s.motors[1]->setVelocityTarget(b.v_ref.vy, 1.0);
  s.motors[kChassisLink]->setVelocityTarget(b.v_ref.psi_dot, 1.0);
  for (Side side : kSides) {
    Impl::Arm& a = s.arms[Index(side)];
    const ArmKinematics& k = m.kinematics(side);
    for (int j = 0; j < kArmDofs; ++j) {
      const AxisLimits lim = m.JointLimits(side, j);
      if (a.stop) {
        StopStep(lim, dt, &a.q_ref[j], &a.v_ref[j]);
      } else {
        TrackStep(a.q_target[j], a.v_target[j], lim, dt, &a.q_ref[j], &a.v_ref[j]);
      }
      if (a.q_ref[j] < k.q_min[j] || a.q_ref[j] > k.q_max[j]) {
        a.q_ref[j] = std::clamp(a.q_ref[j], k.q_min[j], k.q_max[j]);
        a.v_ref[j] = 0.0;
      }
      btMultiBodyJointMotor* motor = s.motors[ArmLink(side, j)].get();
      motor->setPositionTarget(a.q_ref[j], s.motor_kp);
      motor->setVelocityTarget(a.v_ref[j], 1.0);
    }
  }
  for (Side side : kSides) s.ApplyGrip(side);
  s.world->stepSimulation(dt, 0, dt);
  s.t += dt;
  s.Sense();
  s.UpdateState();
  s.step_stats.cpu_s = ThreadCpuSeconds() - cpu_start_s;
  s.step_stats.contact_points = 0;
  for (int i = 0; i < s.dispatcher.getNumManifolds(); ++i)
    s.step_stats.contact_points += s.dispatcher.getManifoldByIndexInternal(i)->getNumContacts();
  if (s.cfg.profile_log_s > 0) {
    s.profile.Add(s.step_stats);
    if (s.profile.steps * dt >= s.cfg.profile_log_s - 1e-9) s.profile.Log(s.t, dt);
  }
}

const RemoteSim::StepStats& RemoteSim::last_step() const { return impl_->step_stats; }

double RemoteSim::time() const { return impl_->t; }
double RemoteSim::period_s() const { return impl_->cfg.time_step_s; }
const RemoteRobotModel& RemoteSim::model() const { return impl_->cfg.robot; }
const ArmState& RemoteSim::arm(Side side) const { return impl_->arm_state[Index(side)]; }
const BaseState& RemoteSim::base() const { return impl_->base_state; }
const std::vector<ObjectState>& RemoteSim::objects() const { return impl_->objects; }
const RemoteSimConfig& RemoteSim::config() const { return impl_->cfg; }
int64_t RemoteSim::grasp_events() const { return impl_->grasp_events; }
int64_t RemoteSim::slip_events() const { return impl_->slip_events; }

int RemoteSim::robot_contact_points() const {
  int n = 0;
  btCollisionDispatcher& d = impl_->dispatcher;
  for (int i = 0; i < d.getNumManifolds(); ++i) {
    const btPersistentManifold* man = d.getManifoldByIndexInternal(i);
    if (btMultiBodyLinkCollider::upcast(man->getBody0()) || btMultiBodyLinkCollider::upcast(man->getBody1()))
      n += man->getNumContacts();
  }
  return n;
}

int RemoteSim::FindObject(const std::string& name) const {
  for (size_t i = 0; i < impl_->objects.size(); ++i)
    if (impl_->objects[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace tp::remote
