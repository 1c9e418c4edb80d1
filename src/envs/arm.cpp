#include "stablebc/envs/arm.h"

#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "stablebc/common/error.h"
#include "stablebc/envs/mujoco_text.h"

namespace stablebc::envs {
namespace {

using Mat3 = std::array<double, 9>;  // row-major

Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return c;
}
Vec3 rotate(const Mat3& r, const Vec3& v) {
  return {r[0] * v[0] + r[1] * v[1] + r[2] * v[2], r[3] * v[0] + r[4] * v[1] + r[5] * v[2],
          r[6] * v[0] + r[7] * v[1] + r[8] * v[2]};
}
Mat3 rot_x(double t) { return {1, 0, 0, 0, std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t)}; }
Mat3 rot_z(double t) { return {std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t), 0, 0, 0, 1}; }
Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Frame k+1's origin in frame k (the rigid link from joint k to joint k+1):
// RotX(alpha) (a, 0, d), with the next joint's parameters.
Vec3 link_offset(int next) {
  return rotate(rot_x(PandaModel::alpha[static_cast<size_t>(next)]),
               {PandaModel::a[static_cast<size_t>(next)], 0.0, PandaModel::d[static_cast<size_t>(next)]});
}

}  // namespace

double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = sub(b, a), ap = sub(p, a);
  const double len2 = dot(ab, ab);
  const double t = len2 > 0 ? std::clamp(dot(ap, ab) / len2, 0.0, 1.0) : 0.0;
  const Vec3 c = add(a, {ab[0] * t, ab[1] * t, ab[2] * t});
  const Vec3 pc = sub(p, c);
  return std::sqrt(dot(pc, pc));
}


ArmPose panda_forward_kinematics(const Joints& q, double tool) {
  ArmPose pose;
  Mat3 r = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  Vec3 o{0, 0, 0};
  for (int i = 0; i < kArmJoints; ++i) {
    const auto k = static_cast<size_t>(i);
    // o_i = o_{i-1} + R_{i-1} RotX(alpha_i) (a_i, 0, d_i); R_i = R_{i-1} RotX(alpha_i) RotZ(q_i)
    o = add(o, rotate(r, link_offset(i)));
    r = mul(mul(r, rot_x(PandaModel::alpha[k])), rot_z(q[k]));
    pose.point[k] = o;
    pose.z_axis[k] = {r[2], r[5], r[8]};
  }
  const Vec3 z = pose.z_axis[6];
  pose.point[7] = add(o, {z[0] * PandaModel::flange, z[1] * PandaModel::flange, z[2] * PandaModel::flange});
  const double reach = PandaModel::flange + tool;
  pose.point[8] = add(o, {z[0] * reach, z[1] * reach, z[2] * reach});
  pose.z_axis[7] = pose.z_axis[8] = z;
  return pose;
}

std::array<double, 21> point_jacobian(const ArmPose& pose, const Vec3& p, int last) {
  std::array<double, 21> j{};
  for (int i = 0; i <= std::min(last, kArmJoints - 1); ++i) {
    const auto& z = pose.z_axis[static_cast<size_t>(i)];
    const Vec3 r = sub(p, pose.point[static_cast<size_t>(i)]);
    const Vec3 c = {z[1] * r[2] - z[2] * r[1], z[2] * r[0] - z[0] * r[2], z[0] * r[1] - z[1] * r[0]};
    for (int a = 0; a < 3; ++a) j[static_cast<size_t>(7 * a + i)] = c[static_cast<size_t>(a)];
  }
  return j;
}

std::string to_string(ArmMode mode) { return mode == ArmMode::kVelocity ? "velocity" : "acceleration"; }

int ArmConfig::substeps() const {
  return std::max(1, static_cast<int>(std::lround(1.0 / (control_hz * timestep))));
}

const std::array<ArmCapsule, 6>& arm_capsules() {
  // base -> joint 1, joint 2 -> 3 (upper arm), 3 -> 4 (elbow), 4 -> 5
  // (forearm), 6 -> 7 (wrist), 7 -> tool point (flange and hand).
  static const std::array<ArmCapsule, 6> capsules = {
      {{-1, 0, 0.07, 0}, {1, 2, 0.06, 2}, {2, 3, 0.06, 3}, {3, 4, 0.055, 4}, {5, 6, 0.05, 6}, {6, 8, 0.045, 7}}};
  return capsules;
}

double arm_clearance(const ArmPose& pose, const Vec3& obstacle, double obstacle_radius) {
  double least = 1e9;
  for (const auto& c : arm_capsules()) {
    const Vec3 a = c.from < 0 ? Vec3{0, 0, 0} : pose.point[static_cast<size_t>(c.from)];
    const Vec3& b = pose.point[static_cast<size_t>(c.to)];
    least = std::min(least, segment_distance(obstacle, a, b) - c.radius - obstacle_radius);
  }
  return least;
}

std::string ArmSim::mjcf(const ArmConfig& c) {
  const auto& capsules = arm_capsules();
  auto capsule_geom = [&](int index, const Vec3& to) {
    return fmt::format(R"(<geom name="link{}" type="capsule" fromto="0 0 0 {:.6f} {:.6f} {:.6f}" size="{}" contype="1" conaffinity="2" rgba="0.92 0.92 0.94 1"/>)",
                       index, to[0], to[1], to[2], capsules[static_cast<size_t>(index)].radius);
  };
  std::string inner;
  // Bodies 7 down to 1, each wrapping the next.
  for (int k = kArmJoints; k >= 1; --k) {
    const auto i = static_cast<size_t>(k - 1);
    std::string geoms;
    Vec3 next_origin{0, 0, 0};
    if (k < kArmJoints) next_origin = link_offset(k);
    else next_origin = {0, 0, PandaModel::flange + c.tool};
    for (int g = 0; g < 6; ++g)
      if (capsules[static_cast<size_t>(g)].frame == k) geoms += capsule_geom(g, next_origin);
    if (k == kArmJoints)
      geoms += fmt::format(R"(<site name="tool" pos="0 0 {:.6f}" size="0.01"/>)", PandaModel::flange + c.tool);
    const double hand = k == kArmJoints ? 0.73 : 0.0;  // the Panda hand rides on link 7
    const Vec3 offset = link_offset(k - 1);
    const double half = PandaModel::alpha[i] / 2;
    inner = fmt::format(
        R"(<body name="link{k}" pos="{px:.6f} {py:.6f} {pz:.6f}" quat="{qw:.12f} {qx:.12f} 0 0">
<joint name="joint{k}" type="hinge" axis="0 0 1" range="{lo} {hi}" limited="true" armature="0.1" damping="0.5"/>
<inertial pos="{cx:.6f} {cy:.6f} {cz:.6f}" mass="{m}" diaginertia="0.02 0.02 0.01"/>
{geoms}
{inner}
</body>)",
        fmt::arg("k", k), fmt::arg("px", offset[0]), fmt::arg("py", offset[1]), fmt::arg("pz", offset[2]),
        fmt::arg("qw", std::cos(half)), fmt::arg("qx", std::sin(half)), fmt::arg("lo", PandaModel::q_min[i]),
        fmt::arg("hi", PandaModel::q_max[i]), fmt::arg("cx", next_origin[0] / 2), fmt::arg("cy", next_origin[1] / 2),
        fmt::arg("cz", next_origin[2] / 2), fmt::arg("m", PandaModel::mass[i] + hand), fmt::arg("geoms", geoms),
        fmt::arg("inner", inner));
  }
  // Contact bits: arm geoms (1) touch the obstacle and the floor (2), never each other.
  return fmt::format(R"(<mujoco model="panda_like_arm">
<compiler angle="radian"/>
<option timestep="{ts}" gravity="0 0 -9.81"/>
<worldbody>
<geom name="floor" type="plane" size="2 2 0.1" contype="2" conaffinity="1"/>
<geom name="link0" type="capsule" fromto="0 0 0 0 0 {d1}" size="{r0}" contype="0" conaffinity="0"/>
{chain}
<body name="obstacle" mocap="true" pos="0.5 0 0.4">
<geom name="obstacle" type="sphere" size="{ro}" contype="2" conaffinity="1" rgba="0.85 0.2 0.2 1"/>
</body>
</worldbody>
</mujoco>
)",
                     fmt::arg("ts", c.timestep), fmt::arg("d1", PandaModel::d[0]), fmt::arg("r0", capsules[0].radius),
                     fmt::arg("chain", inner), fmt::arg("ro", c.obstacle_radius));
}

struct ArmSim::Mj {
  mjModel* model = nullptr;
  mjData* data = nullptr;
  int obstacle_geom = -1, obstacle_mocap = -1, hand_body = -1, tool_site = -1;
  std::array<int, 6> capsule_geom{};
  ~Mj() {
    if (data) mj_deleteData(data);
    if (model) mj_deleteModel(model);
  }
};

ArmSim::ArmSim(ArmConfig config) : c_(config), mj_(std::make_unique<Mj>()) {
  if (!(c_.timestep > 0 && c_.control_hz > 0 && c_.control_hz * c_.timestep <= 1 && c_.obstacle_radius > 0 &&
        c_.servo_kv > 0 && c_.tool >= 0))
    throw InputError(fmt::format("arm: timestep {} s, control rate {} Hz (at most 1/timestep), obstacle radius {} m "
                                 "and servo gain {}/s must be positive, tool {} m not negative",
                                 c_.timestep, c_.control_hz, c_.obstacle_radius, c_.servo_kv, c_.tool));
  mj_->model = load_mjcf_text("arm", mjcf(c_));
  mj_->data = mj_makeData(mj_->model);
  mj_->obstacle_geom = mj_name2id(mj_->model, mjOBJ_GEOM, "obstacle");
  mj_->obstacle_mocap = mj_->model->body_mocapid[mj_name2id(mj_->model, mjOBJ_BODY, "obstacle")];
  mj_->hand_body = mj_name2id(mj_->model, mjOBJ_BODY, "link7");
  mj_->tool_site = mj_name2id(mj_->model, mjOBJ_SITE, "tool");
  for (int g = 0; g < 6; ++g) mj_->capsule_geom[static_cast<size_t>(g)] = mj_name2id(mj_->model, mjOBJ_GEOM, fmt::format("link{}", g).c_str());
  reset({0, -0.785, 0, -2.356, 0, 1.571, 0.785}, {0.5, 0, 0.4}, {0.5, 0.5, 0.4});
}

ArmSim::~ArmSim() = default;

void ArmSim::reset(const Joints& q, const Vec3& goal, const Vec3& obstacle) {
  mjModel* m = mj_->model;
  mjData* d = mj_->data;
  mj_resetData(m, d);
  for (int i = 0; i < kArmJoints; ++i) {
    const auto k = static_cast<size_t>(i);
    d->qpos[i] = std::clamp(std::isfinite(q[k]) ? q[k] : 0.0, PandaModel::q_min[k], PandaModel::q_max[k]);
  }
  goal_ = goal;
  obstacle_ = obstacle;
  for (int a = 0; a < 3; ++a) d->mocap_pos[3 * mj_->obstacle_mocap + a] = obstacle[static_cast<size_t>(a)];
  push_steps_left_ = 0;
  mj_forward(m, d);
  touched_ = false;
  least_clearance_ = 1e9;
  track_contacts();
}

void ArmSim::push(const Vec3& force, double seconds) {
  push_force_ = force;
  push_steps_left_ = std::max(0, static_cast<int>(std::lround(seconds / c_.timestep)));
}

void ArmSim::track_contacts() {
  const mjModel* m = mj_->model;
  const mjData* d = mj_->data;
  for (int i = 0; i < d->ncon; ++i)
    if (d->contact[i].geom1 == mj_->obstacle_geom || d->contact[i].geom2 == mj_->obstacle_geom) touched_ = true;
  const double* o = d->geom_xpos + 3 * mj_->obstacle_geom;
  const Vec3 centre{o[0], o[1], o[2]};
  for (int g = 0; g < 6; ++g) {
    const int id = mj_->capsule_geom[static_cast<size_t>(g)];
    const double* p = d->geom_xpos + 3 * id;
    const double* r = d->geom_xmat + 9 * id;
    const double half = m->geom_size[3 * id + 1];
    const Vec3 a{p[0] - r[2] * half, p[1] - r[5] * half, p[2] - r[8] * half};
    const Vec3 b{p[0] + r[2] * half, p[1] + r[5] * half, p[2] + r[8] * half};
    least_clearance_ =
        std::min(least_clearance_, segment_distance(centre, a, b) - m->geom_size[3 * id] - c_.obstacle_radius);
  }
}

void ArmSim::step(const Joints& u_in) {
  const mjModel* m = mj_->model;
  mjData* d = mj_->data;
  Joints u{};
  const bool velocity = c_.mode == ArmMode::kVelocity;
  for (size_t i = 0; i < u.size(); ++i) {
    const double limit = velocity ? PandaModel::qdot_max[i] : PandaModel::qddot_max[i];
    u[i] = std::clamp(std::isfinite(u_in[i]) ? u_in[i] : 0.0, -limit, limit);
  }
  const int n = c_.substeps();
  const double h = c_.timestep;
  std::array<double, kArmJoints> want{}, tau{};
  for (int s = 0; s < n; ++s) {
    mj_step1(m, d);
    track_contacts();
    for (int i = 0; i < kArmJoints; ++i) {
      const auto k = static_cast<size_t>(i);
      const double qd = d->qvel[i];
      if (velocity) {
        want[k] = c_.servo_kv * (u[k] - qd);
      } else {
        // the commanded acceleration, never driving a joint past its velocity limit
        want[k] = std::clamp(u[k], (-PandaModel::qdot_max[k] - qd) / h, (PandaModel::qdot_max[k] - qd) / h);
      }
    }
    mj_mulM(m, d, tau.data(), want.data());
    for (int i = 0; i < kArmJoints; ++i) {
      const auto k = static_cast<size_t>(i);
      // gravity, Coriolis and the joints' own damping cancelled, within the Panda's torques
      d->qfrc_applied[i] = std::clamp(tau[k] + d->qfrc_bias[i] - d->qfrc_passive[i], -PandaModel::torque_max[k],
                                      PandaModel::torque_max[k]);
    }
    double* f = d->xfrc_applied + 6 * mj_->hand_body;
    for (int a = 0; a < 3; ++a) f[a] = push_steps_left_ > 0 ? push_force_[static_cast<size_t>(a)] : 0.0;
    if (push_steps_left_ > 0) --push_steps_left_;
    mj_step2(m, d);
  }
  mj_kinematics(m, d);
  mj_collision(m, d);
  track_contacts();
}

Joints ArmSim::q() const {
  Joints q{};
  for (int i = 0; i < kArmJoints; ++i) q[static_cast<size_t>(i)] = mj_->data->qpos[i];
  return q;
}

Joints ArmSim::qdot() const {
  Joints v{};
  for (int i = 0; i < kArmJoints; ++i) v[static_cast<size_t>(i)] = mj_->data->qvel[i];
  return v;
}

Vec3 ArmSim::tool_point() const {
  const double* p = mj_->data->site_xpos + 3 * mj_->tool_site;
  return {p[0], p[1], p[2]};
}

double ArmSim::time() const { return mj_->data->time; }
const mjModel* ArmSim::mj_model() const { return mj_->model; }
mjData* ArmSim::mj_data() { return mj_->data; }

}  // namespace stablebc::envs
