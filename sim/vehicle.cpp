// Bullet ground vehicle (see vehicle.hpp).
//
// Body: a compound of a flat box (the chassis, raised above the ground) and four
// spheres at the footprint's corners (the "wheels"). Spheres slide smoothly over
// the internal edges of a triangle mesh, where a box would catch on them; the
// raised chassis meets only walls, obstacles and steep edges. The centre of mass
// sits at the chassis' mid-height (0.275 m by default), where wall contacts act,
// so pushing against a wall does not pitch the body, and the body tips only on
// slopes beyond ~35 deg, well past max_slope_deg.
//
// Drive: every step, the velocity is set kinematically in the tangent plane of
// the body (forward speed along the heading, no side slip, yaw rate about the
// body's up axis), while the normal component and roll/pitch are left to
// Bullet's gravity and contacts, so the vehicle settles on slopes and steps.
#include "sim/vehicle.hpp"

#include <BulletCollision/CollisionDispatch/btInternalEdgeUtility.h>
#include <BulletCollision/CollisionShapes/btTriangleInfoMap.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace explore {
namespace {

constexpr double kGravity = 9.81;          // m/s^2
constexpr double kTouchDistance = 0.01;    // m: a contact point this close counts as touching
constexpr double kTiltDamping = 0.9;       // per step: roll/pitch rates decay, the body settles
constexpr double kStallCommand = 0.5;      // m/s: only commands above this can stall
constexpr double kStallFraction = 0.1;     // actual/commanded speed below this = stalled
constexpr double kMeshMargin = 0.005;      // m: small margin on the world's triangles
// A wheel contact whose face normal is steep (|n.z| below the vehicle's obstacle_normal_z)
// and whose edge-to-centre direction rises at least kEdgeNormalZ (the edge 0.3 r or more
// below the wheel's centre) is an edge the wheel rolls on.
constexpr double kEdgeNormalZ = 0.3;

// What the contact callback, a process-wide Bullet hook, needs of the vehicle whose
// body it sees: reached through the body's user pointer.
struct WheelEdgeRule {
  double steep_normal_z = 0.5;  // VehicleParams::obstacle_normal_z
};

btVector3 toBt(const Eigen::Vector3d& v) {
  return btVector3(static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()), static_cast<btScalar>(v.z()));
}
Eigen::Vector3d toEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

// Bullet calls this for contacts with the world mesh (CF_CUSTOM_MATERIAL_CALLBACK):
// contact normals at internal edges of the mesh are snapped to the triangle's
// normal, so that wheels rolling over a tiled floor do not bump at every seam.
bool adjustInternalEdges(btManifoldPoint& cp, const btCollisionObjectWrapper* w0, int part0, int index0,
                         const btCollisionObjectWrapper* w1, int part1, int index1) {
  // Only acts when the first wrapper is a mesh triangle; try both orders.
  btAdjustInternalEdgeContacts(cp, w1, w0, part1, index1);
  btAdjustInternalEdgeContacts(cp, w0, w1, part0, index0);
  // A wheel (sphere) on a real edge below its centre, a curb's or a step's: the snap
  // above leaves the face's normal, level on the curb's front, and the solver then pushes
  // the wheel straight back while the drive pushes it on, an impulse below the centre of
  // mass that pitched the body nose-down (a wheel grazing a curb's end at 2 m/s flipped
  // it). The true normal of a sphere's contact is from the contact to its centre.
  const bool a_is_wheel = w0->getCollisionShape()->getShapeType() == SPHERE_SHAPE_PROXYTYPE;
  const bool b_is_wheel = w1->getCollisionShape()->getShapeType() == SPHERE_SHAPE_PROXYTYPE;
  if (a_is_wheel == b_is_wheel) return true;
  const btCollisionObjectWrapper* wheel = a_is_wheel ? w0 : w1;
  const auto* rule = static_cast<const WheelEdgeRule*>(wheel->getCollisionObject()->getUserPointer());
  if (rule == nullptr) return true;
  const btVector3 centre = wheel->getWorldTransform().getOrigin();
  const btVector3 on_mesh = a_is_wheel ? cp.getPositionWorldOnB() : cp.getPositionWorldOnA();
  btVector3 g = centre - on_mesh;  // mesh to wheel centre
  const btScalar len = g.length();
  if (len < btScalar(1e-6)) return true;
  g /= len;
  const btVector3 n_mesh_to_wheel = a_is_wheel ? cp.m_normalWorldOnB : -cp.m_normalWorldOnB;
  // Only where the face is steep (a wall's or a curb's side) and the edge lies well below
  // the centre; on the ground and on walls beside the wheel nothing changes.
  if (std::abs(n_mesh_to_wheel.z()) >= btScalar(rule->steep_normal_z) || g.z() < btScalar(kEdgeNormalZ)) return true;
  const btScalar r = static_cast<const btSphereShape*>(wheel->getCollisionShape())->getRadius();
  cp.m_distance1 = len - r;
  if (a_is_wheel) {
    cp.m_normalWorldOnB = g;
    cp.m_positionWorldOnA = centre - g * r;
  } else {
    cp.m_normalWorldOnB = -g;
    cp.m_positionWorldOnB = centre - g * r;
  }
  return true;
}

void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("vehicle: " + what);
}

}  // namespace

struct Vehicle::Impl {
  VehicleParams p;
  double dt = 0.005;
  long steps = 0;

  // Geometry (ground-contact frame: origin at the bottom centre, z up).
  double wheel_r = 0.1;
  double com_h = 0.275;  // centre of mass above the ground contact
  double chassis_bottom = 0.15;  // chassis box bottom above the ground contact

  // Static world mesh, kept alive for Bullet.
  std::vector<float> verts;
  std::vector<int> tris;
  std::unique_ptr<btTriangleIndexVertexArray> mesh_array;
  std::unique_ptr<btBvhTriangleMeshShape> mesh_shape;
  std::unique_ptr<btTriangleInfoMap> edge_info;
  std::unique_ptr<btRigidBody> ground;

  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<btDiscreteDynamicsWorld> world;

  std::unique_ptr<btBoxShape> chassis;
  std::unique_ptr<btSphereShape> wheel;
  std::unique_ptr<btCompoundShape> body_shape;
  std::unique_ptr<btDefaultMotionState> motion;
  std::unique_ptr<btRigidBody> body;

  // Command and drive state.
  double cmd_forward = 0.0, cmd_yaw_rate = 0.0;
  double speed = 0.0;  // rate-limited forward speed the drive applies
  bool grounded = false;
  bool obstacle = false;
  bool touching = false;
  struct Contact {
    Eigen::Vector3d n;  // unit normal, pointing from the obstacle into the body
    Eigen::Vector3d p;  // contact point on the body, world frame
  };
  std::vector<Contact> obstacle_contacts;
  std::vector<Contact> step_contacts;  // wheels on the edge of a curb or step they can climb
  std::vector<Contact> touch_contacts;  // every contact touching, whatever its kind
  WheelEdgeRule edge_rule;  // the body's user pointer, for the contact callback

  // Collision events.
  long collisions = 0;
  bool in_episode = false;
  double quiet_time = 0.0;
  double stall_time = 0.0;

  void classifyContacts();
  // Does every touching contact lie on one side of the centre of mass `com` along the
  // body's lateral axis `lateral`, beyond a quarter of the wheels' offset from it?
  bool heldOnOneSide(const Eigen::Vector3d& com, const Eigen::Vector3d& lateral) const;
  // Centre (world) of the wheel nearest to point p.
  Eigen::Vector3d wheelCentre(const Eigen::Vector3d& p) const;
  // A steep contact of the wheel centred at c at point p: does the world's face there
  // rise more than step_height above the wheel's bottom?
  bool faceAboveStep(const Eigen::Vector3d& c, const Eigen::Vector3d& p) const;
};

Eigen::Vector3d Vehicle::Impl::wheelCentre(const Eigen::Vector3d& pt) const {
  const btTransform& T = body->getWorldTransform();
  const double wx = p.length / 2 - wheel_r, wy = p.width / 2 - wheel_r;
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  double best_d = 1e300;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d c = toEigen(T * toBt({(i & 1) ? wx : -wx, (i & 2) ? wy : -wy, wheel_r - com_h}));
    if ((c - pt).squaredNorm() < best_d) best_d = (c - pt).squaredNorm(), best = c;
  }
  return best;
}

bool Vehicle::Impl::faceAboveStep(const Eigen::Vector3d& centre, const Eigen::Vector3d& pt) const {
  if (!ground) return false;
  // A level ray step_height + 1 cm above the wheel's bottom, from the wheel's centre
  // towards the contact: it hits a wall or a high step, and passes over a curb whose
  // edge the wheel rolls on. Level, not in the body's plane: a body pitched on the
  // curb's edge would aim it into the curb's top. (The contact normal is no guide: at
  // internal edges it is snapped to the face's, horizontal on a curb's side.)
  Eigen::Vector3d d(pt.x() - centre.x(), pt.y() - centre.y(), 0.0);
  if (d.norm() < 1e-6) return false;  // under the wheel: ground
  d.normalize();
  const Eigen::Vector3d from(centre.x(), centre.y(), centre.z() - wheel_r + p.step_height + 0.01);
  const Eigen::Vector3d to = from + d * (1.5 * wheel_r);
  btTransform tf, tt;
  tf.setIdentity();
  tt.setIdentity();
  tf.setOrigin(toBt(from));
  tt.setOrigin(toBt(to));
  btCollisionWorld::ClosestRayResultCallback hit(toBt(from), toBt(to));
  btCollisionWorld::rayTestSingle(tf, tt, ground.get(), mesh_shape.get(), ground->getWorldTransform(), hit);
  return hit.hasHit();
}

bool Vehicle::Impl::heldOnOneSide(const Eigen::Vector3d& com, const Eigen::Vector3d& lateral) const {
  if (touch_contacts.empty()) return false;
  const double margin = 0.25 * (p.width / 2 - wheel_r);
  double lo = 1e300, hi = -1e300;
  for (const Contact& c : touch_contacts) {
    const double l = (c.p - com).dot(lateral);
    lo = std::min(lo, l);
    hi = std::max(hi, l);
  }
  return lo > margin || hi < -margin;
}

void Vehicle::Impl::classifyContacts() {
  grounded = obstacle = touching = false;
  obstacle_contacts.clear();
  step_contacts.clear();
  touch_contacts.clear();
  const btTransform& T = body->getWorldTransform();
  const Eigen::Vector3d up = toEigen(T.getBasis().getColumn(2));
  const Eigen::Vector3d origin = toEigen(T.getOrigin()) - up * com_h;  // ground contact
  const int nm = dispatcher->getNumManifolds();
  for (int i = 0; i < nm; ++i) {
    const btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
    const bool body_is_a = m->getBody0() == body.get();
    if (!body_is_a && m->getBody1() != body.get()) continue;
    for (int k = 0; k < m->getNumContacts(); ++k) {
      const btManifoldPoint& pt = m->getContactPoint(k);
      if (pt.getDistance() > kTouchDistance) continue;
      touching = true;
      // The normal on B points towards A.
      const Eigen::Vector3d n = toEigen(pt.m_normalWorldOnB) * (body_is_a ? 1.0 : -1.0);
      const Eigen::Vector3d at = toEigen(body_is_a ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
      touch_contacts.push_back({n, at});
      if (std::abs(n.z()) < p.obstacle_normal_z) {
        // Below the chassis only the wheels reach; a wheel on a curb's edge climbs it.
        if ((at - origin).dot(up) < chassis_bottom - 0.01) {
          const Eigen::Vector3d c = wheelCentre(at);
          if (!faceAboveStep(c, at)) {
            grounded = true;
            if ((c - at).norm() > 1e-6) step_contacts.push_back({(c - at).normalized(), at});
            continue;
          }
        }
        obstacle = true;
        obstacle_contacts.push_back({n, at});
      } else {
        grounded = true;
      }
    }
  }
}

Vehicle::Vehicle(const TriangleMesh& mesh, const Pose& start, const VehicleParams& params)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.p = params;
  const VehicleParams& p = s.p;
  check(p.length > 0 && p.width > 0 && p.body_height > 0, "length, width and body_height must be > 0");
  check(p.mass > 0, "mass must be > 0");
  check(p.physics_hz > 0, "physics_hz must be > 0");
  check(p.max_speed >= 0 && p.max_accel > 0 && p.max_yaw_rate_deg >= 0,
        "max_speed, max_yaw_rate_deg must be >= 0 and max_accel > 0");
  check(p.obstacle_normal_z > 0 && p.obstacle_normal_z < 1, "obstacle_normal_z must be in (0, 1)");
  check(p.stall_time_s > 0 && p.collision_gap_s >= 0, "stall_time_s must be > 0 and collision_gap_s >= 0");
  check(p.max_slope_deg > 0 && p.max_slope_deg < 90, "max_slope_deg must be in (0, 90)");
  check(p.step_height >= 0, "step_height must be >= 0");
  s.dt = 1.0 / p.physics_hz;

  s.config = std::make_unique<btDefaultCollisionConfiguration>();
  s.dispatcher = std::make_unique<btCollisionDispatcher>(s.config.get());
  s.broadphase = std::make_unique<btDbvtBroadphase>();
  s.solver = std::make_unique<btSequentialImpulseConstraintSolver>();
  s.world = std::make_unique<btDiscreteDynamicsWorld>(s.dispatcher.get(), s.broadphase.get(),
                                                      s.solver.get(), s.config.get());
  s.world->setGravity(btVector3(0, 0, static_cast<btScalar>(-kGravity)));

  // World mesh: one static BVH triangle mesh. Quantized BVHs address at most 2^21
  // triangles per part, so big worlds are split into parts sharing the vertices.
  const int nv = static_cast<int>(mesh.vertices.size());
  if (!mesh.triangles.empty()) {
    s.verts.resize(3 * mesh.vertices.size());
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) s.verts[3 * i + k] = mesh.vertices[i][k];
    s.tris.resize(3 * mesh.triangles.size());
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const int idx = mesh.triangles[i][k];
        check(idx >= 0 && idx < nv, "world mesh triangle index " + std::to_string(idx) + " out of range");
        s.tris[3 * i + k] = idx;
      }
    s.mesh_array = std::make_unique<btTriangleIndexVertexArray>();
    constexpr int kPart = 1 << 20;
    const int nt = static_cast<int>(mesh.triangles.size());
    for (int t0 = 0; t0 < nt; t0 += kPart) {
      btIndexedMesh part;
      part.m_numTriangles = std::min(kPart, nt - t0);
      part.m_triangleIndexBase = reinterpret_cast<const unsigned char*>(s.tris.data() + 3 * t0);
      part.m_triangleIndexStride = 3 * sizeof(int);
      part.m_numVertices = nv;
      part.m_vertexBase = reinterpret_cast<const unsigned char*>(s.verts.data());
      part.m_vertexStride = 3 * sizeof(float);
      part.m_indexType = PHY_INTEGER;
      part.m_vertexType = PHY_FLOAT;
      s.mesh_array->addIndexedMesh(part, PHY_INTEGER);
    }
    s.mesh_shape = std::make_unique<btBvhTriangleMeshShape>(s.mesh_array.get(), true, true);
    s.mesh_shape->setMargin(static_cast<btScalar>(kMeshMargin));
    s.edge_info = std::make_unique<btTriangleInfoMap>();
    btGenerateInternalEdgeInfo(s.mesh_shape.get(), s.edge_info.get());
    btRigidBody::btRigidBodyConstructionInfo ci(0, nullptr, s.mesh_shape.get());
    ci.m_friction = 0;  // the drive sets tangential motion itself
    ci.m_restitution = 0;
    s.ground = std::make_unique<btRigidBody>(ci);
    s.ground->setCollisionFlags(s.ground->getCollisionFlags() | btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK);
    gContactAddedCallback = adjustInternalEdges;  // process-wide hook; stateless
    s.world->addRigidBody(s.ground.get());
  }

  // Vehicle body, in a frame whose origin is the centre of mass.
  const double L = p.length, W = p.width, H = p.body_height;
  s.wheel_r = std::min({0.1, 0.2 * std::min(L, W), 0.4 * H});
  // Chassis bottom clears the wheels' contact by half a wheel radius more than the
  // wheels themselves, so that ramp starts and crests touch only the wheels.
  const double chassis_bottom = std::min(1.5 * s.wheel_r, 0.6 * H);
  s.chassis_bottom = chassis_bottom;
  // Centre of mass at the chassis' mid-height: walls then push through it (no
  // pitching up against a wall); still low enough to tip only beyond ~35 deg.
  s.com_h = (chassis_bottom + H) / 2;
  s.chassis = std::make_unique<btBoxShape>(
      btVector3(static_cast<btScalar>(L / 2), static_cast<btScalar>(W / 2),
                static_cast<btScalar>((H - chassis_bottom) / 2)));
  s.chassis->setMargin(static_cast<btScalar>(std::min(0.01, 0.1 * (H - chassis_bottom))));
  s.wheel = std::make_unique<btSphereShape>(static_cast<btScalar>(s.wheel_r));
  s.body_shape = std::make_unique<btCompoundShape>();
  btTransform tr;
  tr.setIdentity();
  tr.setOrigin(toBt({0, 0, (chassis_bottom + H) / 2 - s.com_h}));
  s.body_shape->addChildShape(tr, s.chassis.get());
  const double wx = L / 2 - s.wheel_r, wy = W / 2 - s.wheel_r;
  for (int i = 0; i < 4; ++i) {
    tr.setOrigin(toBt({(i & 1) ? wx : -wx, (i & 2) ? wy : -wy, s.wheel_r - s.com_h}));
    s.body_shape->addChildShape(tr, s.wheel.get());
  }
  btVector3 inertia;
  btBoxShape(btVector3(static_cast<btScalar>(L / 2), static_cast<btScalar>(W / 2), static_cast<btScalar>(H / 2)))
      .calculateLocalInertia(static_cast<btScalar>(p.mass), inertia);

  // Start: ground contact at start.position, a hair above the ground.
  const Eigen::Matrix3d R = start.rotation();
  const Eigen::Vector3d com = start.position + R * Eigen::Vector3d(0, 0, s.com_h + 0.002);
  const Eigen::Quaterniond q(R);
  btTransform init(btQuaternion(static_cast<btScalar>(q.x()), static_cast<btScalar>(q.y()),
                                static_cast<btScalar>(q.z()), static_cast<btScalar>(q.w())),
                   toBt(com));
  s.motion = std::make_unique<btDefaultMotionState>(init);
  btRigidBody::btRigidBodyConstructionInfo ci(static_cast<btScalar>(p.mass), s.motion.get(),
                                              s.body_shape.get(), inertia);
  ci.m_friction = 0;
  ci.m_restitution = 0;
  s.body = std::make_unique<btRigidBody>(ci);
  s.body->setActivationState(DISABLE_DEACTIVATION);
  s.edge_rule.steep_normal_z = p.obstacle_normal_z;
  s.body->setUserPointer(&s.edge_rule);
  // Continuous collision as a safety net against tunnelling through thin walls.
  s.body->setCcdMotionThreshold(static_cast<btScalar>(0.5 * s.wheel_r));
  s.body->setCcdSweptSphereRadius(static_cast<btScalar>(0.8 * s.wheel_r));
  s.world->addRigidBody(s.body.get());
}

Vehicle::~Vehicle() {
  if (!impl_) return;
  if (impl_->body) impl_->world->removeRigidBody(impl_->body.get());
  if (impl_->ground) impl_->world->removeRigidBody(impl_->ground.get());
}

void Vehicle::setCommand(double forward, double yaw_rate) {
  const VehicleParams& p = impl_->p;
  const double wmax = p.max_yaw_rate_deg * M_PI / 180.0;
  impl_->cmd_forward = std::isfinite(forward) ? std::clamp(forward, -p.max_speed, p.max_speed) : 0.0;
  impl_->cmd_yaw_rate = std::isfinite(yaw_rate) ? std::clamp(yaw_rate, -wmax, wmax) : 0.0;
}

void Vehicle::step() {
  Impl& s = *impl_;
  const VehicleParams& p = s.p;
  const double dt = s.dt;
  btRigidBody& b = *s.body;
  const btMatrix3x3& basis = b.getWorldTransform().getBasis();
  const Eigen::Vector3d fwd = toEigen(basis.getColumn(0));
  const Eigen::Vector3d up = toEigen(basis.getColumn(2));
  // Heading in the body's tangent plane; side slip removed.
  const Eigen::Vector3d t = (fwd - fwd.dot(up) * up).normalized();
  const Eigen::Vector3d v = toEigen(b.getLinearVelocity());
  const Eigen::Vector3d w = toEigen(b.getAngularVelocity());

  // Rate-limited forward speed.
  const double dv = p.max_accel * dt;
  s.speed = std::clamp(s.cmd_forward, s.speed - dv, s.speed + dv);

  const double tilt_deg = std::acos(std::clamp(up.z(), -1.0, 1.0)) * 180.0 / M_PI;
  Eigen::Vector3d v_new;
  if (s.grounded && tilt_deg <= p.max_slope_deg) {
    // Drive: tangential velocity commanded; normal velocity from gravity/contacts.
    // The tangential pull of gravity is cancelled (the wheels hold the slope).
    const Eigen::Vector3d g(0, 0, -kGravity);
    const Eigen::Vector3d g_tan = g - g.dot(up) * up;
    v_new = s.speed * t + v.dot(up) * up - g_tan * dt;
    // Never drive a contact point into an obstacle: slide along it, and when the
    // turn sweeps a corner into it, let the obstacle shove the body aside. Left to
    // the solver, these impulses fight the kinematic drive and tip the body.
    const Eigen::Vector3d com = toEigen(b.getWorldTransform().getOrigin());
    for (const Impl::Contact& c : s.obstacle_contacts) {
      Eigen::Vector3d n = c.n - c.n.dot(up) * up;  // in the tangent plane
      if (n.norm() < 1e-6) continue;
      n.normalize();
      const double into = v_new.dot(n) + s.cmd_yaw_rate * up.cross(c.p - com).dot(n);
      if (into < 0) v_new -= into * n;
    }
    // Held on one side only (every contact left of the centre of mass, or every one
    // right of it: the far wheels are in the air), the drive does not push into that
    // side's edges. Its push is kinematic, of any force; a real drive's is bounded by
    // the traction of the wheels on the ground, which the far ones no longer have.
    // Left in, the push at a kerb's edge below the centre of mass tripped the body
    // about that edge: driving along a 5 cm kerb at 2 m/s, 5 deg towards it, it rode
    // the edge rolled 24 deg (2 collisions on the decks' walkway). Only edges along the
    // body (their normal within 45 deg of its lateral axis) trip it so; one across its
    // way (a curb met nearly square, one front wheel climbing first) it climbs. Ground
    // it can hold (within max_slope_deg) is no edge: a 19 deg ramp's normal has n.z 0.946.
    const Eigen::Vector3d lateral = toEigen(basis.getColumn(1));
    Eigen::Vector3d lateral_level(lateral.x(), lateral.y(), 0.0);
    if (lateral_level.norm() > 1e-6 && s.heldOnOneSide(com, lateral)) {
      lateral_level.normalize();
      const double ground_z = std::cos(p.max_slope_deg * M_PI / 180.0);
      for (const Impl::Contact& c : s.touch_contacts) {
        Eigen::Vector3d n(c.n.x(), c.n.y(), 0.0);  // level part of the normal
        if (c.n.z() >= ground_z || n.norm() < 1e-6) continue;
        n.normalize();
        if (std::abs(n.dot(lateral_level)) < std::sqrt(0.5)) continue;  // across the body's way
        const double into = v_new.dot(n);
        if (into < 0) v_new -= into * n;
      }
    }
    // A wheel on a curb's edge rolls up over it: the motion into the edge (along the
    // edge-to-centre direction) is turned along it, up and on. Left to the solver, the
    // push at the wheel pitched the body nose-down onto the edge at low speed (28 deg at
    // 0.3 m/s on a 5 cm curb) and it never got up.
    for (const Impl::Contact& c : s.step_contacts) {
      const double into = v_new.dot(c.n);
      if (into < 0) v_new -= into * c.n;
    }
  } else if (s.grounded) {
    // Too steep to hold: no traction, the body slides down, slowed as by friction.
    v_new = v.dot(up) * up + 0.95 * (v - v.dot(up) * up);
    s.speed = v.dot(t);
  } else {
    // Airborne: ballistic, the drive has nothing to push on.
    v_new = v;
  }
  const Eigen::Vector3d w_tilt = w - w.dot(up) * up;
  const Eigen::Vector3d w_new = kTiltDamping * w_tilt + s.cmd_yaw_rate * up;
  b.setLinearVelocity(toBt(v_new));
  b.setAngularVelocity(toBt(w_new));

  // maxSubSteps = 0: exactly one step of dt, deterministic.
  s.world->stepSimulation(static_cast<btScalar>(dt), 0, static_cast<btScalar>(dt));
  ++s.steps;

  s.classifyContacts();
  const double actual = forwardSpeed();
  // Pushing against an obstacle: the drive's speed follows what the body really does,
  // so that it does not lurch off at full speed once free.
  if (s.obstacle && std::abs(s.speed) > std::abs(actual) + dv)
    s.speed = actual + (s.speed > 0 ? dv : -dv);

  // Collision events: an episode starts with an obstacle contact or a hard stop
  // (commanded to move, not moving, touching something) and ends after a quiet gap.
  const double cmd = std::abs(s.cmd_forward);
  const bool stalled_now = cmd > kStallCommand && std::abs(actual) < kStallFraction * cmd && s.touching;
  s.stall_time = stalled_now ? s.stall_time + dt : 0.0;
  const bool active = s.obstacle || s.stall_time >= p.stall_time_s;
  if (active) {
    if (!s.in_episode) ++s.collisions;
    s.in_episode = true;
    s.quiet_time = 0.0;
  } else {
    s.quiet_time += dt;
    if (s.quiet_time >= p.collision_gap_s) s.in_episode = false;
  }
}

double Vehicle::dt() const { return impl_->dt; }
double Vehicle::time() const { return impl_->steps * impl_->dt; }

Pose Vehicle::pose() const {
  const btTransform& T = impl_->body->getWorldTransform();
  const btMatrix3x3& B = T.getBasis();
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = B[r][c];
  Pose pose;
  pose.position = toEigen(T.getOrigin()) - R.col(2) * impl_->com_h;
  // ZYX Euler angles (Pose::rotation() = Rz(yaw) Ry(pitch) Rx(roll)).
  pose.yaw = std::atan2(R(1, 0), R(0, 0));
  pose.pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  pose.roll = std::atan2(R(2, 1), R(2, 2));
  return pose;
}

Pose Vehicle::sensorPose() const {
  Pose s = pose();
  s.position += s.rotation().col(2) * impl_->p.sensor_height;
  return s;
}

double Vehicle::forwardSpeed() const {
  const btRigidBody& b = *impl_->body;
  return toEigen(b.getLinearVelocity()).dot(toEigen(b.getWorldTransform().getBasis().getColumn(0)));
}

long Vehicle::collisions() const { return impl_->collisions; }
const VehicleParams& Vehicle::params() const { return impl_->p; }

}  // namespace explore
