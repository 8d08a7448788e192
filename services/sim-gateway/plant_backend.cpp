#include "plant_backend.hpp"

#include <stdexcept>
#include <string>

#include "pkm/sim/plant.hpp"
#include "pkm/sim/plant_interface.hpp"

namespace pkm::svc {

namespace {

class PlantBackend final : public GatewayBackend {
 public:
  PlantBackend(const model::Mechanism& m, const GatewayConfig& cfg, sim::PlantKind kind) {
    sim::PlantOptions po;
    po.period = cfg.period;
    po.substeps = cfg.substeps;
    po.encoders.noise_stddev = cfg.encoder_noise;
    po.encoders.seed = cfg.seed;
    plant_ = sim::makePlant(kind, m, po);
    if (plant_->reset(cfg.initial, Eigen::Vector2d::Zero()) != kin::Status::kOk) {
      throw std::runtime_error("gateway.initial (" + std::to_string(cfg.initial.x()) + ", " +
                               std::to_string(cfg.initial.y()) +
                               ") is not a regular point of the configured branch");
    }
    const int n = static_cast<int>(m.actuated.size());
    tau_.setZero(n);
    qa_.setZero(n);
  }

  bool start(const std::atomic<bool>& /*stop*/, GatewayContext& /*ctx*/) override { return true; }

  // The plant has been stepped over the period that ends now (afterPublish); latch the torque
  // for the next one.
  void write(const GatewayCommand& c, GatewayContext& /*ctx*/) override { tau_ = c.torque; }

  void read(GatewayFeedback& fb) override {
    plant_->readEncoders(qa_);
    for (int k = 0; k < qa_.size(); ++k) {
      fb.position(k) = qa_(k);
      fb.torque(k) = tau_(k);
    }
  }

  void afterPublish(GatewayContext& ctx) override {
    const kin::Status st = plant_->step(tau_);
    if (st != kin::Status::kOk && !fault_) {
      fault_ = true;
      ctx.event(Level::kError, "plant step failed; drives faulted", static_cast<double>(st));
    }
  }

  void reset(GatewayContext& /*ctx*/) override { fault_ = false; }
  void shutdown(GatewayContext& /*ctx*/) override { tau_.setZero(); }

  bool faulted(int /*k*/) const override { return fault_; }

  DriveState driveState(int k, const OperatorGate& gate, bool tripped) const override {
    if (gate.faulted(k) || fault_) return DriveState::kFault;
    if (gate.estop() || !gate.enabled()) return DriveState::kDisabled;
    if (tripped) return DriveState::kQuickStop;
    return DriveState::kEnabled;
  }

  std::uint32_t faultCode(int k, const OperatorGate& gate) const override {
    return gate.faulted(k) ? 0x5400u : (fault_ ? 0x6100u : 0u);
  }

  const char* statusMessage(const OperatorGate& /*gate*/, const char* reason) const override {
    return reason;
  }

  const char* watchdogReason() const override { return "watchdog: no valid command, zero torque"; }
  const char* watchdogLogText() const override {
    return "watchdog: zero torque from the next cycle (cycles since the last valid command, "
           "since its cycle)";
  }

 private:
  std::unique_ptr<sim::PlantInterface> plant_;
  kin::ActuatorVector tau_, qa_;
  bool fault_ = false;
};

}  // namespace

std::unique_ptr<GatewayBackend> makePlantBackend(const model::Mechanism& m,
                                                 const GatewayConfig& cfg, sim::PlantKind kind) {
  return std::make_unique<PlantBackend>(m, cfg, kind);
}

}  // namespace pkm::svc
