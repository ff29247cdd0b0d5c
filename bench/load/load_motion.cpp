// The load tool's two motions (see load_motion.hpp).
#include "load_motion.hpp"

#include "drivers/sim/sources.hpp"

namespace graspd::bench {

namespace {

namespace cg = drivers::cyberglove;
namespace gy = drivers::gypsy;
namespace sim = drivers::sim;

class SyntheticMotion final : public LoadMotion {
 public:
  std::string describe() const override { return "synthetic (Gypsy ArmMotionSource, glove emulator's own cycle)"; }
  cg::EmulatorConfig glove_config() const override { return {}; }
  gy::EmulatorConfig exo_config() const override { return {}; }
  gy::ChannelSource& exo_source() override { return arm_; }
  bool sets_hand() const override { return false; }
  bool set_hand(std::vector<std::uint8_t>&, const cg::RecordFormat&, core::Nanos) override { return true; }

 private:
  gy::ArmMotionSource arm_;
};

class SimMotion final : public LoadMotion {
 public:
  explicit SimMotion(const sim::TrialSequence& sequence)
      : sequence_(sequence), exo_(sequence, sim::DeviceClockModel{0.0}, false) {}
  std::string describe() const override {
    return "simulated subject " + sequence_.subject().id + " (" + std::to_string(sequence_.trials().size()) +
           " trials a pass, " + (sequence_.loops() ? "looping" : "once") + ")";
  }
  cg::EmulatorConfig glove_config() const override {
    cg::EmulatorConfig c;
    c.sensors = static_cast<int>(sequence_.subject().glove.sensors);
    c.right_hand = sequence_.subject().hand == core::Hand::right;
    return c;
  }
  gy::EmulatorConfig exo_config() const override {
    gy::EmulatorConfig c;
    c.channels = static_cast<int>(sequence_.subject().exo.channels());
    return c;
  }
  gy::ChannelSource& exo_source() override { return exo_; }
  bool sets_hand() const override { return true; }
  bool set_hand(std::vector<std::uint8_t>& bytes, const cg::RecordFormat& format, core::Nanos session_ns) override {
    const std::vector<std::uint16_t> values = sim::glove_values_at(sequence_, sim::DeviceClockModel{0.0}, session_ns);
    return sim::replace_record_values(bytes, format, values);
  }

 private:
  const sim::TrialSequence& sequence_;
  sim::SessionExoSource exo_;
};

}  // namespace

std::unique_ptr<LoadMotion> synthetic_motion() { return std::make_unique<SyntheticMotion>(); }

std::unique_ptr<LoadMotion> sim_motion(const sim::TrialSequence& sequence) {
  return std::make_unique<SimMotion>(sequence);
}

}  // namespace graspd::bench
