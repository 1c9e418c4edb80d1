#include "stablebc/envs/air_hockey_table.h"

#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "stablebc/common/error.h"
#include "stablebc/envs/mujoco_text.h"

namespace stablebc::envs {

int AirHockeyTableConfig::substeps() const {
  return std::max(1, static_cast<int>(std::lround(1.0 / (control_hz * timestep))));
}

Vec2 command_velocity(const AirHockeyTableConfig& c, const Vec2& u) {
  auto finite = [](double v) { return std::isfinite(v) ? v : 0.0; };
  return {std::clamp(c.command_x_scale * finite(u[0]), -c.command_x_limit, c.command_x_limit),
          std::clamp(finite(u[1]), -c.command_y_limit, c.command_y_limit)};
}

std::string AirHockeyTable::mjcf(const AirHockeyTableConfig& c) {
  const double rim = 0.025, h = 0.05;  // rim half thickness, half height
  const double length = c.far_x - c.near_x;
  const double side_cx = c.near_x + length / 2 + rim / 2, side_half = length / 2 + rim / 2 + 0.1;
  // Contact bits: the puck (1) touches rims (2) and the paddle (4); the
  // paddle and rims never touch (the workspace keeps the paddle inside).
  return fmt::format(
      R"(<mujoco model="air_hockey_table">
  <option timestep="{ts}" gravity="0 0 0"/>
  <default>
    <geom condim="1" solref="{tc} {dr}" solimp="0.99 0.999 0.0005"/>
  </default>
  <worldbody>
    <geom name="far_rim" type="box" pos="{farx} 0 {h}" size="{rim} {farw} {h}" contype="2" conaffinity="1"/>
    <geom name="left_rim" type="box" pos="{scx} {sy} {h}" size="{sh} {rim} {h}" contype="2" conaffinity="1"/>
    <geom name="right_rim" type="box" pos="{scx} {nsy} {h}" size="{sh} {rim} {h}" contype="2" conaffinity="1"/>
    <body name="puck" pos="0 0 {h}">
      <joint name="puck_x" type="slide" axis="1 0 0" damping="{pd}"/>
      <joint name="puck_y" type="slide" axis="0 1 0" damping="{pd}"/>
      <geom name="puck" type="sphere" size="{pr}" mass="{pm}" contype="1" conaffinity="1"/>
    </body>
    <body name="paddle" pos="0 0 {h}">
      <joint name="paddle_x" type="slide" axis="1 0 0"/>
      <joint name="paddle_y" type="slide" axis="0 1 0"/>
      <geom name="paddle" type="sphere" size="{dr_}" mass="1.0" contype="4" conaffinity="1"/>
    </body>
  </worldbody>
  <actuator>
    <velocity name="paddle_vx" joint="paddle_x" kv="200"/>
    <velocity name="paddle_vy" joint="paddle_y" kv="200"/>
  </actuator>
</mujoco>
)",
      fmt::arg("ts", c.timestep), fmt::arg("tc", c.contact_timeconst), fmt::arg("dr", c.contact_dampratio),
      fmt::arg("farx", c.far_x + rim), fmt::arg("rim", rim), fmt::arg("farw", c.half_width + 2 * rim),
      fmt::arg("h", h), fmt::arg("scx", side_cx), fmt::arg("sy", c.half_width + rim),
      fmt::arg("nsy", -(c.half_width + rim)), fmt::arg("sh", side_half), fmt::arg("pd", c.puck_damping),
      fmt::arg("pr", c.puck_radius), fmt::arg("pm", c.puck_mass), fmt::arg("dr_", c.paddle_radius));
}

struct AirHockeyTable::Mj {
  mjModel* model = nullptr;
  mjData* data = nullptr;
  int puck_geom = -1, paddle_geom = -1, far_rim = -1, left_rim = -1, right_rim = -1;
  int puck_qpos = -1, paddle_qpos = -1, puck_dof = -1, paddle_dof = -1;
  ~Mj() {
    if (data) mj_deleteData(data);
    if (model) mj_deleteModel(model);
  }
};

AirHockeyTable::AirHockeyTable(AirHockeyTableConfig config) : c_(config), mj_(std::make_unique<Mj>()) {
  if (!(c_.far_x > c_.near_x && c_.half_width > 0 && c_.paddle_min_x < c_.paddle_max_x &&
        c_.paddle_max_abs_y + c_.paddle_radius <= c_.half_width && c_.timestep > 0 && c_.control_hz > 0))
    throw InputError("air hockey table: inconsistent geometry or rates in the table config");
  mj_->model = load_mjcf_text("air hockey table", mjcf(c_));
  mj_->data = mj_makeData(mj_->model);
  auto geom = [&](const char* n) { return mj_name2id(mj_->model, mjOBJ_GEOM, n); };
  mj_->puck_geom = geom("puck");
  mj_->paddle_geom = geom("paddle");
  mj_->far_rim = geom("far_rim");
  mj_->left_rim = geom("left_rim");
  mj_->right_rim = geom("right_rim");
  const int puck_joint = mj_name2id(mj_->model, mjOBJ_JOINT, "puck_x");
  const int paddle_joint = mj_name2id(mj_->model, mjOBJ_JOINT, "paddle_x");
  mj_->puck_qpos = mj_->model->jnt_qposadr[puck_joint];
  mj_->paddle_qpos = mj_->model->jnt_qposadr[paddle_joint];
  mj_->puck_dof = mj_->model->jnt_dofadr[puck_joint];
  mj_->paddle_dof = mj_->model->jnt_dofadr[paddle_joint];
  reset({0.5 * (c_.near_x + c_.far_x), 0}, {0, 0}, {c_.paddle_min_x, 0});
}

AirHockeyTable::~AirHockeyTable() = default;

void AirHockeyTable::reset(const Vec2& puck, const Vec2& puck_velocity, const Vec2& paddle) {
  mj_resetData(mj_->model, mj_->data);
  mjData* d = mj_->data;
  d->qpos[mj_->paddle_qpos] = std::clamp(paddle[0], c_.paddle_min_x, c_.paddle_max_x);
  d->qpos[mj_->paddle_qpos + 1] = std::clamp(paddle[1], -c_.paddle_max_abs_y, c_.paddle_max_abs_y);
  place_puck(puck, puck_velocity);
}

void AirHockeyTable::place_puck(const Vec2& puck, const Vec2& puck_velocity) {
  mjData* d = mj_->data;
  d->qpos[mj_->puck_qpos] = puck[0];
  d->qpos[mj_->puck_qpos + 1] = puck[1];
  d->qvel[mj_->puck_dof] = puck_velocity[0];
  d->qvel[mj_->puck_dof + 1] = puck_velocity[1];
  mj_forward(mj_->model, mj_->data);
}

TableEvents AirHockeyTable::step(const Vec2& u) {
  const double period = 1.0 / c_.control_hz;
  Vec2 v = command_velocity(c_, u);
  const Vec2 p = paddle();
  // The workspace: never command a move that ends outside it.
  const double lo[2] = {c_.paddle_min_x, -c_.paddle_max_abs_y}, hi[2] = {c_.paddle_max_x, c_.paddle_max_abs_y};
  for (int k = 0; k < 2; ++k) {
    const double next = p[k] + v[k] * period;
    if (next > hi[k]) v[k] = (hi[k] - p[k]) / period;
    if (next < lo[k]) v[k] = (lo[k] - p[k]) / period;
  }
  mjData* d = mj_->data;
  d->ctrl[0] = v[0];
  d->ctrl[1] = v[1];
  TableEvents e;
  const int n = c_.substeps();
  for (int s = 0; s < n; ++s) {
    mj_step(mj_->model, d);
    for (int i = 0; i < d->ncon; ++i) {
      const int g1 = d->contact[i].geom1, g2 = d->contact[i].geom2;
      if (g1 != mj_->puck_geom && g2 != mj_->puck_geom) continue;
      const int other = g1 == mj_->puck_geom ? g2 : g1;
      if (other == mj_->paddle_geom) e.paddle_contact = true;
      if (other == mj_->far_rim) e.far_rim_contact = true;
      if (other == mj_->left_rim || other == mj_->right_rim) e.side_rim_contact = true;
    }
  }
  return e;
}

Vec2 AirHockeyTable::puck() const {
  return {mj_->data->qpos[mj_->puck_qpos], mj_->data->qpos[mj_->puck_qpos + 1]};
}
Vec2 AirHockeyTable::puck_velocity() const {
  return {mj_->data->qvel[mj_->puck_dof], mj_->data->qvel[mj_->puck_dof + 1]};
}
Vec2 AirHockeyTable::paddle() const {
  return {mj_->data->qpos[mj_->paddle_qpos], mj_->data->qpos[mj_->paddle_qpos + 1]};
}

}  // namespace stablebc::envs
