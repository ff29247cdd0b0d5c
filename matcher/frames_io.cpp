// Frames interchange (nlohmann-json): one frame a line, errors that name line and field, atomic whole-file write.
#include "matcher/frames_io.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

namespace graspd::matcher {

using json = nlohmann::ordered_json;  // keeps the documented key order in output

namespace {

struct FieldError {
  std::string field;
  std::string what;
};

const json* find(const json& obj, const char* key) {
  auto it = obj.find(key);
  return it == obj.end() || it->is_null() ? nullptr : &*it;
}

const json& need(const json& obj, const char* key, const std::string& field) {
  const json* v = find(obj, key);
  if (v == nullptr) throw FieldError{field, "missing"};
  return *v;
}

double number(const json& v, const std::string& field) {
  if (!v.is_number()) throw FieldError{field, "expected a number"};
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw FieldError{field, "not a finite number"};
  return d;
}

core::Vec3 vec3(const json& v, const std::string& field) {
  if (!v.is_array() || v.size() != 3) throw FieldError{field, "expected an array of 3 numbers"};
  return {number(v[0], field + "[0]"), number(v[1], field + "[1]"), number(v[2], field + "[2]")};
}

std::string text(const json& v, const std::string& field) {
  if (!v.is_string() || v.get_ref<const std::string&>().empty()) throw FieldError{field, "expected a non-empty string"};
  return v.get<std::string>();
}

ObjectBox object_box(const json& o, std::string& name) {
  if (!o.is_object()) throw FieldError{"object", "expected an object {\"name\",\"center\",\"size\"[,\"margin\"]}"};
  name = text(need(o, "name", "object.name"), "object.name");
  ObjectBox b;
  b.center_m = vec3(need(o, "center", "object.center"), "object.center");
  b.size_m = vec3(need(o, "size", "object.size"), "object.size");
  if (b.size_m.x < 0 || b.size_m.y < 0 || b.size_m.z < 0) throw FieldError{"object.size", "sizes must be >= 0"};
  if (const json* m = find(o, "margin")) {
    if (!m->is_number()) throw FieldError{"object.margin", "expected a number (metres)"};
    b.margin_m = m->get<double>();
    if (auto why = margin_problem(b.margin_m)) throw FieldError{"object.margin", std::string(*why)};
  }
  return b;
}

std::array<core::Vec3, kKeypoints> keypoints(const json& v) {
  if (!v.is_array() || v.size() != kKeypoints) throw FieldError{"keypoints", "expected 8 points [x,y,z]"};
  std::array<core::Vec3, kKeypoints> k;
  for (int i = 0; i < kKeypoints; ++i) k[i] = vec3(v[i], "keypoints[" + std::to_string(i) + "]");
  return k;
}

// cf from the keypoints and the subject's flat/fist spreads: d = mean fingertip-to-palm-centroid distance.
double cf_from_spread(const json& j, const std::optional<std::array<core::Vec3, kKeypoints>>& k) {
  const json& s = need(j, "spread", "cf");  // neither "cf" nor "spread": name the one that is wanted
  if (!s.is_object()) throw FieldError{"spread", "expected {\"flat\": metres, \"fist\": metres}"};
  const double flat = number(need(s, "flat", "spread.flat"), "spread.flat");
  const double fist = number(need(s, "fist", "spread.fist"), "spread.fist");
  if (!(flat > fist)) throw FieldError{"spread.fist", "must be smaller than spread.flat"};
  if (!k) throw FieldError{"keypoints", "missing (needed to compute cf from \"spread\")"};
  core::Vec3 centroid;
  for (int i = 5; i < kKeypoints; ++i) centroid += (*k)[i];
  centroid *= 1.0 / 3.0;
  double d = 0.0;
  for (int i = 0; i < 5; ++i) d += core::distance((*k)[i], centroid);
  return (d / 5.0 - fist) / (flat - fist);
}

FrameRecord frame_from(const json& j, std::vector<std::string>* joints_out) {
  FrameRecord f;
  f.sequence = text(need(j, "sequence", "sequence"), "sequence");
  f.subject = text(need(j, "subject", "subject"), "subject");
  f.object = object_box(need(j, "object", "object"), f.object_name);
  const double t = number(need(j, "t", "t"), "t");
  if (std::fabs(t) > 9.0e9) throw FieldError{"t", "out of range (seconds)"};
  f.t_ns = std::llround(t * 1e9);
  const json* s = find(j, "shoulder");
  const json* e = find(j, "elbow");
  const json* w = find(j, "wrist");
  if (s != nullptr || e != nullptr || w != nullptr) {
    f.positions = ArmPositions{vec3(need(j, "shoulder", "shoulder"), "shoulder"),
                               vec3(need(j, "elbow", "elbow"), "elbow"), vec3(need(j, "wrist", "wrist"), "wrist")};
  }
  if (const json* a = find(j, "arm")) {
    if (!a->is_object()) throw FieldError{"arm", "expected {\"velocity\",\"pole\",\"forearm\"}"};
    f.components = ArmComponents{vec3(need(*a, "velocity", "arm.velocity"), "arm.velocity"),
                                 vec3(need(*a, "pole", "arm.pole"), "arm.pole"),
                                 vec3(need(*a, "forearm", "arm.forearm"), "arm.forearm")};
  }
  if (!f.positions && !f.components) {
    throw FieldError{"wrist", "missing (a line gives shoulder, elbow and wrist, or \"arm\")"};
  }
  if (const json* eff = find(j, "effector")) {
    f.effector_m = vec3(*eff, "effector");
  } else if (f.positions) {
    f.effector_m = f.positions->wrist_m;
  } else {
    throw FieldError{"effector", "missing (required when the wrist is not given)"};
  }
  const json& hand = need(j, "hand", "hand");
  if (!hand.is_array() || hand.empty()) throw FieldError{"hand", "expected an array of joint angles (radians)"};
  for (std::size_t i = 0; i < hand.size(); ++i)
    f.hand_rad.push_back(number(hand[i], "hand[" + std::to_string(i) + "]"));
  if (const json* k = find(j, "keypoints")) f.keypoints_m = keypoints(*k);
  if (const json* cf = find(j, "cf")) {
    f.cf = number(*cf, "cf");
  } else {
    f.cf = cf_from_spread(j, f.keypoints_m);
  }
  if (const json* names = find(j, "joints"); names != nullptr && joints_out != nullptr) {
    if (!names->is_array() || names->size() != hand.size()) {
      throw FieldError{"joints", "expected " + std::to_string(hand.size()) + " names (one per hand angle)"};
    }
    joints_out->clear();
    for (std::size_t i = 0; i < names->size(); ++i)
      joints_out->push_back(text((*names)[i], "joints[" + std::to_string(i) + "]"));
  }
  return f;
}

json vec_json(const core::Vec3& v) { return json::array({v.x, v.y, v.z}); }

core::Error line_error(const std::string& source, std::size_t n, const std::string& what) {
  return core::make_error(source + " line " + std::to_string(n) + ": " + what);
}

}  // namespace

core::Result<FrameRecord> parse_frame_line(std::string_view line, std::vector<std::string>* joints_out) {
  json j;
  try {
    j = json::parse(line);
  } catch (const json::parse_error& e) {
    return core::make_error("not JSON (byte " + std::to_string(e.byte) + ")");
  } catch (const json::exception& e) {
    return core::make_error(std::string("not usable JSON: ") + e.what());
  }
  if (!j.is_object()) return core::make_error("expected a JSON object");
  try {
    return frame_from(j, joints_out);
  } catch (const FieldError& e) {
    return core::make_error("field \"" + e.field + "\": " + e.what);
  } catch (const json::exception& e) {
    return core::make_error(std::string("bad value: ") + e.what());
  }
}

std::string format_frame_line(const FrameRecord& f, std::span<const std::string> joints) {
  json object = {{"name", f.object_name}, {"center", vec_json(f.object.center_m)}, {"size", vec_json(f.object.size_m)}};
  if (f.object.margin_m != 0.0) object["margin"] = f.object.margin_m;
  json j = {
      {"sequence", f.sequence}, {"subject", f.subject}, {"object", object}, {"t", static_cast<double>(f.t_ns) / 1e9}};
  if (f.positions) {
    j["shoulder"] = vec_json(f.positions->shoulder_m);
    j["elbow"] = vec_json(f.positions->elbow_m);
    j["wrist"] = vec_json(f.positions->wrist_m);
  }
  if (f.components) {
    j["arm"] = {{"velocity", vec_json(f.components->velocity)},
                {"pole", vec_json(f.components->pole)},
                {"forearm", vec_json(f.components->forearm)}};
  }
  if (!f.positions || !(f.effector_m == f.positions->wrist_m)) j["effector"] = vec_json(f.effector_m);
  j["hand"] = f.hand_rad;
  if (!joints.empty()) j["joints"] = std::vector<std::string>(joints.begin(), joints.end());
  if (f.keypoints_m) {
    json k = json::array();
    for (const core::Vec3& p : *f.keypoints_m) k.push_back(vec_json(p));
    j["keypoints"] = k;
  }
  j["cf"] = f.cf;
  return j.dump();
}

core::Result<std::vector<FrameSequence>> read_frames(std::istream& in, const std::string& source) {
  std::vector<FrameSequence> seqs;
  std::vector<std::string> file_joints, line_joints;
  std::optional<std::size_t> hand_count;
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    line_joints.clear();
    auto f = parse_frame_line(line, &line_joints);
    if (!f) return line_error(source, n, f.error().message);
    FrameRecord& r = f.value();
    if (hand_count && r.hand_rad.size() != *hand_count) {
      return line_error(source, n,
                        "field \"hand\": " + std::to_string(r.hand_rad.size()) + " angles, earlier lines have " +
                            std::to_string(*hand_count));
    }
    hand_count = r.hand_rad.size();
    if (!line_joints.empty()) {
      if (!file_joints.empty() && line_joints != file_joints) {
        return line_error(source, n, "field \"joints\": differs from the names given earlier in the file");
      }
      file_joints = line_joints;
    }
    if (seqs.empty() || seqs.back().id != r.sequence) {
      for (const FrameSequence& s : seqs) {
        if (s.id == r.sequence) {
          return line_error(source, n,
                            "field \"sequence\": \"" + r.sequence +
                                "\" again after other sequences (a sequence's lines must be consecutive)");
        }
      }
      seqs.push_back(FrameSequence{r.sequence, r.subject, r.object_name, r.object, {}, {}});
    } else {
      FrameSequence& s = seqs.back();
      if (r.subject != s.subject) {
        return line_error(source, n, "field \"subject\": differs within sequence \"" + s.id + "\"");
      }
      if (r.object_name != s.object_name) {
        return line_error(source, n, "field \"object.name\": differs within sequence \"" + s.id + "\"");
      }
      if (r.t_ns <= s.frames.back().t_ns) {
        return line_error(source, n, "field \"t\": not after the previous line's time in sequence \"" + s.id + "\"");
      }
    }
    seqs.back().frames.push_back(std::move(r));
  }
  if (in.bad()) return core::make_error(source + ": read error");
  for (FrameSequence& s : seqs) s.joint_names = file_joints;
  return seqs;
}

core::Result<std::vector<FrameSequence>> read_frames(const std::string& path) {
  std::ifstream in(path);
  if (!in) return core::make_error(path + ": cannot open for reading: " + std::strerror(errno), errno);
  return read_frames(in, path);
}

std::string format_frames(std::span<const FrameSequence> seqs) {
  std::string out;
  for (const FrameSequence& s : seqs) {
    bool first = true;
    for (const FrameRecord& f : s.frames) {
      out += format_frame_line(f, first ? std::span<const std::string>(s.joint_names) : std::span<const std::string>{});
      out += '\n';
      first = false;
    }
  }
  return out;
}

namespace {

core::Status sys_error(const std::string& path, const char* step) {
  const int err = errno;
  return core::make_error(path + ": " + step + ": " + std::strerror(err), err);
}

}  // namespace

core::Status write_frames(const std::string& path, std::span<const FrameSequence> seqs) {
  const std::string body = format_frames(seqs);
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return sys_error(tmp, "open");
  std::size_t done = 0;
  while (done < body.size()) {
    const ssize_t n = ::write(fd, body.data() + done, body.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      core::Status st = sys_error(tmp, "write");
      ::close(fd);
      ::unlink(tmp.c_str());
      return st;
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    core::Status st = sys_error(tmp, "fsync");
    ::close(fd);
    ::unlink(tmp.c_str());
    return st;
  }
  if (::close(fd) != 0) {
    core::Status st = sys_error(tmp, "close");
    ::unlink(tmp.c_str());
    return st;
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    core::Status st = sys_error(path, "rename");
    ::unlink(tmp.c_str());
    return st;
  }
  const std::size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return sys_error(dir, "open directory");
  const int rc = ::fsync(dfd);
  ::close(dfd);
  if (rc != 0) return sys_error(dir, "fsync directory");
  return core::ok_status();
}

}  // namespace graspd::matcher
