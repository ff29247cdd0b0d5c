// Hand model geometry (conventions in hand_model.hpp) and the convergence factor.
#include "core/hand_model.hpp"

#include <cmath>
#include <string>

#include "core/rotation.hpp"

namespace graspd::core {
namespace {

using S = HandSensor;

constexpr std::size_t at(S s) { return static_cast<std::size_t>(s); }

// A long finger in hand coordinates, fractions of hand_m.
struct FingerBones {
  Vec3 mcp;
  std::array<double, 3> bone;  // proximal, middle, distal phalanx
  S mcp_sensor, pip_sensor, dip_sensor;
  double arch_share;           // how much of the palm arch rotates this metacarpal
};

constexpr std::array<FingerBones, 4> kLongFingers = {{
    {{0.100, 0.0, 0.430}, {0.265, 0.143, 0.097}, S::index_mcp, S::index_pip, S::index_dip, 0.0},
    {{0.000, 0.0, 0.445}, {0.277, 0.170, 0.108}, S::middle_mcp, S::middle_pip, S::middle_dip, 0.0},
    {{-0.090, 0.0, 0.420}, {0.259, 0.165, 0.107}, S::ring_mcp, S::ring_pip, S::ring_dip, 0.5},
    {{-0.175, 0.0, 0.380}, {0.206, 0.117, 0.093}, S::pinkie_mcp, S::pinkie_pip, S::pinkie_dip, 1.0},
}};

constexpr Vec3 kThumbCmc{0.090, 0.030, 0.080};
constexpr std::array<double, 3> kThumbBones = {0.251, 0.196, 0.158};  // metacarpal, proximal, distal
constexpr Vec3 kPalmBase{-0.040, 0.0, 0.120};

// Sensor positions that an 18-sensor glove lacks (the DIPs), in 22-sensor order.
constexpr std::array<std::size_t, 4> kDipSlots = {at(S::index_dip), at(S::middle_dip), at(S::ring_dip),
                                                  at(S::pinkie_dip)};

// Spread of each long finger about the palmar axis (+ = radial); the middle finger is the reference.
std::array<double, 4> finger_spread(const Handshape& h) {
  const double mi = h[at(S::middle_index_abduction)];
  const double rm = h[at(S::ring_middle_abduction)];
  const double pr = h[at(S::pinkie_ring_abduction)];
  return {mi, 0.0, -rm, -rm - pr};
}

Vec3 long_fingertip(const FingerBones& f, const Handshape& h, double spread, const Mat3& arch) {
  const double sb = std::sin(spread), cb = std::cos(spread);
  const double joints[3] = {h[at(f.mcp_sensor)], h[at(f.pip_sensor)], h[at(f.dip_sensor)]};
  Vec3 p = f.mcp;
  double flex = 0.0;
  for (int k = 0; k < 3; ++k) {
    flex += joints[k];
    const double cf = std::cos(flex);
    p += Vec3{sb * cf, std::sin(flex), cb * cf} * f.bone[k];
  }
  return arch * p;
}

Vec3 thumb_tip(const Handshape& h) {
  // Rest metacarpal direction and the direction its joints flex toward (ulnar and palmar), hand coordinates.
  static const Vec3 d0 = unit_or_zero({0.55, 0.25, 0.80});
  static const Vec3 f0 = [] {
    const Vec3 g{-0.4, 0.9, 0.0};
    return unit_or_zero(g - d0 * dot(g, d0));
  }();
  const Mat3 r = rot_z(h[at(S::thumb_rotation)]) * rot_y(h[at(S::thumb_abduction)]);
  const Vec3 d = r * d0;
  const Vec3 f = r * f0;
  Vec3 p = kThumbCmc + d * kThumbBones[0];
  const double mcp = h[at(S::thumb_mcp)];
  const double ip = mcp + h[at(S::thumb_ip)];
  p += (d * std::cos(mcp) + f * std::sin(mcp)) * kThumbBones[1];
  p += (d * std::cos(ip) + f * std::sin(ip)) * kThumbBones[2];
  return p;
}

// Keypoints in hand coordinates before wrist pitch and yaw, in units of hand_m.
HandKeypoints unit_keypoints(const Handshape& h) {
  const std::array<double, 4> spread = finger_spread(h);
  const double arch = h[at(S::palm_arch)];
  HandKeypoints k;
  k.fingertips[0] = thumb_tip(h);
  Mat3 pinkie_arch;
  for (std::size_t i = 0; i < kLongFingers.size(); ++i) {
    const Mat3 r = kLongFingers[i].arch_share == 0.0 ? Mat3{} : rot_z(-arch * kLongFingers[i].arch_share);
    if (i == 3) pinkie_arch = r;
    k.fingertips[i + 1] = long_fingertip(kLongFingers[i], h, spread[i], r);
  }
  k.palm = {kLongFingers[0].mcp, pinkie_arch * kLongFingers[3].mcp, kPalmBase};
  return k;
}

HandKeypoints transformed(const HandKeypoints& k, double scale, const Mat3& r) {
  HandKeypoints out;
  for (std::size_t i = 0; i < kFingers; ++i) out.fingertips[i] = r * k.fingertips[i] * scale;
  for (std::size_t i = 0; i < kPalmPoints; ++i) out.palm[i] = r * k.palm[i] * scale;
  return out;
}

Mat3 wrist_rotation(const Handshape& h) { return rot_x(-h[at(S::wrist_pitch)]) * rot_y(h[at(S::wrist_yaw)]); }

}  // namespace

Handshape expand_to_22(std::span<const double> angles, const HandModelOptions& options) {
  Handshape h{};
  if (angles.size() >= kMaxGloveSensors) {
    for (std::size_t i = 0; i < kMaxGloveSensors; ++i) h[i] = angles[i];
    return h;
  }
  std::size_t src = 0;
  for (std::size_t i = 0; i < kMaxGloveSensors && src < angles.size(); ++i) {
    bool is_dip = false;
    for (std::size_t d : kDipSlots) is_dip = is_dip || d == i;
    if (!is_dip) h[i] = angles[src++];
  }
  for (std::size_t d : kDipSlots) h[d] = options.dip_from_pip * h[d - 1];  // each DIP follows its PIP
  return h;
}

HandKeypoints hand_keypoints_local(const Handshape& shape, double hand_m) {
  return transformed(unit_keypoints(shape), hand_m, wrist_rotation(shape));
}

HandKeypoints hand_keypoints(const Handshape& shape, double hand_m, const WristFrame& wrist) {
  HandKeypoints k = hand_keypoints_local(shape, hand_m);
  for (Vec3& p : k.fingertips) p = wrist.to_lab(p);
  for (Vec3& p : k.palm) p = wrist.to_lab(p);
  return k;
}

double mean_fingertip_spread(const HandKeypoints& k) {
  Vec3 centroid;
  for (const Vec3& p : k.palm) centroid += p;
  centroid *= 1.0 / static_cast<double>(kPalmPoints);
  double sum = 0.0;
  for (const Vec3& p : k.fingertips) sum += distance(p, centroid);
  return sum / static_cast<double>(kFingers);
}

Result<HandModel> HandModel::create(const Subject& subject, const HandModelOptions& options) {
  if (Status st = validate_subject(subject); !st) return st.error();
  HandModel m;
  m.glove_ = subject.glove;
  m.options_ = options;
  m.hand_m_ = subject.arm.hand_m;
  m.d_flat_ = mean_fingertip_spread(hand_keypoints_local(m.handshape(std::span(subject.glove.flat_raw)), m.hand_m_));
  m.d_fist_ = mean_fingertip_spread(hand_keypoints_local(m.handshape(std::span(subject.glove.fist_raw)), m.hand_m_));
  if (!(m.d_flat_ - m.d_fist_ > 1e-3 * m.hand_m_)) {
    return make_error("subject " + subject.id + ": glove.fist_raw: the fist pose's fingertip spread (" +
                      std::to_string(m.d_fist_) + " m) must be smaller than the flat hand's (glove.flat_raw, " +
                      std::to_string(m.d_flat_) + " m)");
  }
  return m;
}

Handshape HandModel::handshape(std::span<const std::uint16_t> raw) const {
  std::array<double, kMaxGloveSensors> angles{};
  glove_angles_rad(glove_, raw, angles);
  return expand_to_22(std::span(angles.data(), glove_.sensors), options_);
}

Handshape HandModel::handshape(std::span<const double> raw) const {
  std::array<double, kMaxGloveSensors> angles{};
  glove_angles_rad(glove_, raw, angles);
  return expand_to_22(std::span(angles.data(), glove_.sensors), options_);
}

double HandModel::convergence_factor(const HandKeypoints& keypoints) const {
  return (mean_fingertip_spread(keypoints) - d_fist_) / (d_flat_ - d_fist_);
}

double HandModel::convergence_factor(const Handshape& shape) const {
  return (mean_fingertip_spread(unit_keypoints(shape)) * hand_m_ - d_fist_) / (d_flat_ - d_fist_);
}

}  // namespace graspd::core
