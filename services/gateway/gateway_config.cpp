#include "gateway_config.hpp"

#include "pkm/model/yaml_field.hpp"

namespace pkm::svc {

GatewayConfig loadGatewayConfig(const std::string& path) {
  const std::string text = model::readConfigFile(path);
  const model::Field root = model::Field::root(&path, model::parseYaml(text, path));
  GatewayConfig c;
  const model::Field g = root.child("gateway");
  if (!g.defined()) return c;
  g.rejectUnknownKeys({"period", "substeps", "watchdog_cycles", "stale_cycles", "reject_factor",
                       "lockstep_timeout", "initial", "status_period", "encoder_noise", "seed"});
  if (auto f = g.child("period"); f.defined()) c.period = f.positive();
  if (auto f = g.child("substeps"); f.defined()) {
    c.substeps = f.integer();
    if (c.substeps < 1 || c.substeps > 100) f.fail("must be 1..100");
  }
  if (auto f = g.child("watchdog_cycles"); f.defined()) {
    c.watchdog_cycles = f.integer();
    if (c.watchdog_cycles < 1) f.fail("must be at least 1");
  }
  if (auto f = g.child("stale_cycles"); f.defined()) {
    c.stale_cycles = f.integer();
    if (c.stale_cycles < 1) f.fail("must be at least 1");
  }
  if (auto f = g.child("reject_factor"); f.defined()) {
    c.reject_factor = f.positive();
    if (c.reject_factor < 1.0) f.fail("must be at least 1 (1: reject anything above the limit)");
  }
  if (auto f = g.child("lockstep_timeout"); f.defined()) c.lockstep_timeout = f.positive();
  if (auto f = g.child("initial"); f.defined()) c.initial = f.vector2();
  if (auto f = g.child("status_period"); f.defined()) c.status_period = f.positive();
  if (auto f = g.child("encoder_noise"); f.defined()) c.encoder_noise = f.nonNegative();
  if (auto f = g.child("seed"); f.defined()) c.seed = static_cast<unsigned>(f.integer());
  return c;
}

}  // namespace pkm::svc
