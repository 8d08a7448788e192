#include "pkm/canopen/can_config.hpp"

#include <cmath>

#include "pkm/model/yaml_field.hpp"

namespace pkm::canopen {

CanBusConfig loadCanConfig(const std::string& path, const model::Mechanism& m) {
  const std::string text = model::readConfigFile(path);
  const model::Field root = model::Field::root(&path, model::parseYaml(text, path));
  const model::Field s = root.required("drives_can");
  s.rejectUnknownKeys(
      {"transport", "bitrate", "master_node_id", "heartbeat_period_ms", "heartbeat_timeout_ms",
       "master_heartbeat_period_ms", "master_heartbeat_timeout_ms", "sdo_timeout_ms", "sdo_retries",
       "boot_timeout_ms", "transition_timeout_ms", "missed_pdo_limit", "tpdo_timeout_ms",
       "quick_stop_option", "reset_faults_at_startup", "velocity_pdo", "sync_counter", "drives"});
  CanBusConfig c;
  NetworkConfig& n = c.network;
  auto ms = [](const model::Field& f, int lo, int hi) {
    const int v = f.integer();
    if (v < lo || v > hi) f.fail("must be " + std::to_string(lo) + ".." + std::to_string(hi));
    return v;
  };
  if (auto f = s.child("transport"); f.defined()) c.transport = f.text();
  if (auto f = s.child("bitrate"); f.defined()) c.bitrate = ms(f, 10000, 1000000);
  if (auto f = s.child("master_node_id"); f.defined()) n.master_node_id = ms(f, 1, 127);
  if (auto f = s.child("heartbeat_period_ms"); f.defined()) n.heartbeat_period_ms = ms(f, 1, 65535);
  if (auto f = s.child("heartbeat_timeout_ms"); f.defined())
    n.heartbeat_timeout_ns = ms(f, 1, 65535) * 1'000'000LL;
  if (auto f = s.child("master_heartbeat_period_ms"); f.defined())
    n.master_heartbeat_period_ms = ms(f, 1, 65535);
  if (auto f = s.child("master_heartbeat_timeout_ms"); f.defined())
    n.master_heartbeat_timeout_ms = ms(f, 1, 65535);
  if (auto f = s.child("sdo_timeout_ms"); f.defined())
    n.sdo_timeout_ns = ms(f, 1, 60000) * 1'000'000LL;
  if (auto f = s.child("sdo_retries"); f.defined()) n.sdo_retries = ms(f, 0, 10);
  if (auto f = s.child("boot_timeout_ms"); f.defined())
    n.boot_timeout_ns = ms(f, 1, 600000) * 1'000'000LL;
  if (auto f = s.child("transition_timeout_ms"); f.defined())
    n.transition_timeout_ns = ms(f, 1, 60000) * 1'000'000LL;
  if (auto f = s.child("missed_pdo_limit"); f.defined()) n.missed_pdo_limit = ms(f, 1, 1000);
  if (auto f = s.child("tpdo_timeout_ms"); f.defined())
    c.tpdo_timeout_ns = ms(f, 1, 10000) * 1'000'000LL;
  if (auto f = s.child("quick_stop_option"); f.defined()) {
    const int v = f.integer();
    if (v != 0 && v != 1 && v != 2 && v != 5 && v != 6) f.fail("must be 0, 1, 2, 5 or 6 (605Ah)");
    n.quick_stop_option = static_cast<std::int16_t>(v);
  }
  if (auto f = s.child("reset_faults_at_startup"); f.defined())
    n.reset_faults_at_startup = f.boolean();
  if (auto f = s.child("velocity_pdo"); f.defined()) n.velocity_pdo = f.boolean();
  if (auto f = s.child("sync_counter"); f.defined()) {
    const int v = f.integer();
    if (v != 0 && (v < 2 || v > 240 || v % 4 == 1)) {
      f.fail(
          "must be 0 (no SYNC counter) or 2..240 (1019h), not 1 modulo 4 (the echo is its "
          "two low bits)");
    }
    n.sync_counter = v;
  }
  if (n.heartbeat_timeout_ns <= n.heartbeat_period_ms * 1'000'000LL) {
    s.child("heartbeat_timeout_ms").fail("must be longer than heartbeat_period_ms");
  }
  if (n.master_heartbeat_timeout_ms <= n.master_heartbeat_period_ms) {
    s.child("master_heartbeat_timeout_ms").fail("must be longer than master_heartbeat_period_ms");
  }

  const model::Field list = s.required("drives");
  const std::size_t count = list.sequenceSize();
  const int num_chains = m.numChains();
  std::vector<bool> have(m.actuated.size(), false);
  n.drives.assign(m.actuated.size(), DriveConfig{});
  for (std::size_t i = 0; i < count; ++i) {
    const model::Field d = list.element(i);
    d.rejectUnknownKeys(
        {"joint", "node_id", "encoder_counts", "gear_ratio", "direction", "zero", "rated_torque"});
    const model::Field jf = d.required("joint");
    const auto joint = model::parseJointName(jf.text(), num_chains);
    if (!joint) jf.fail("'" + jf.text() + "' is not a joint of this mechanism");
    std::size_t k = m.actuated.size();
    for (std::size_t a = 0; a < m.actuated.size(); ++a) {
      if (m.actuated[a] == *joint) k = a;
    }
    if (k == m.actuated.size()) jf.fail("joint " + jf.text() + " is not actuated");
    if (have[k]) jf.fail("joint " + jf.text() + " listed twice");
    have[k] = true;
    const model::Drive* md = m.driveFor(*joint);
    if (md == nullptr) jf.fail("joint " + jf.text() + " has no drive in the drives: section");
    DriveConfig& dc = n.drives[k];
    dc.joint = *joint;
    dc.name = model::jointName(*joint, num_chains);
    dc.torque_limit = md->torque_limit;
    dc.node_id = ms(d.required("node_id"), 1, 127);
    dc.scaling.gear_ratio = md->gear_ratio;
    if (auto f = d.child("gear_ratio"); f.defined()) {
      dc.scaling.gear_ratio = f.positive();
      if (std::fabs(dc.scaling.gear_ratio - md->gear_ratio) > 1e-12 * md->gear_ratio) {
        f.fail("differs from the mechanism's drive gear_ratio " + std::to_string(md->gear_ratio));
      }
    }
    const double motor_counts = md->encoder_counts / dc.scaling.gear_ratio;
    dc.scaling.encoder_counts = static_cast<int>(std::lround(motor_counts));
    if (auto f = d.child("encoder_counts"); f.defined()) {
      dc.scaling.encoder_counts = ms(f, 1, 1 << 30);
      if (md->encoder_counts > 0 &&
          std::fabs(dc.scaling.encoder_counts * dc.scaling.gear_ratio - md->encoder_counts) > 0.5) {
        f.fail("encoder_counts x gear_ratio must equal the mechanism's " +
               std::to_string(md->encoder_counts) + " counts per joint revolution");
      }
    }
    if (dc.scaling.encoder_counts <= 0)
      d.fail("encoder_counts missing (the mechanism's drive has none)");
    if (auto f = d.child("direction"); f.defined()) {
      dc.scaling.direction = f.integer();
      if (dc.scaling.direction != 1 && dc.scaling.direction != -1) f.fail("must be 1 or -1");
    }
    if (auto f = d.child("zero"); f.defined()) dc.scaling.zero = f.number();
    dc.scaling.rated_torque = d.required("rated_torque").positive();
  }
  for (std::size_t k = 0; k < have.size(); ++k) {
    if (!have[k]) {
      list.fail("no entry for actuated joint " + model::jointName(m.actuated[k], num_chains));
    }
  }
  for (std::size_t a = 0; a < n.drives.size(); ++a) {
    for (std::size_t b = a + 1; b < n.drives.size(); ++b) {
      if (n.drives[a].node_id == n.drives[b].node_id)
        list.fail("node_id " + std::to_string(n.drives[a].node_id) + " used twice");
    }
    if (n.drives[a].node_id == n.master_node_id) list.fail("node_id equals master_node_id");
  }
  return c;
}

}  // namespace pkm::canopen
