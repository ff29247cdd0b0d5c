// graspd.toml parsing: every key typed and range-checked, unknown keys refused, errors name the key.
#include "daemon/config.hpp"

#include <arpa/inet.h>
#include <grp.h>

#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

namespace graspd::daemon {
namespace {

[[noreturn]] void fail(const std::string& origin, const std::string& key, const std::string& what,
                       const toml::source_region* where = nullptr) {
  if (where && where->begin.line > 0) throw ConfigError(fmt::format("{}:{}: {}: {}", origin, where->begin.line, key, what));
  throw ConfigError(fmt::format("{}: {}: {}", origin, key, what));
}

// A table being read: typed getters that name the full key, and a check that nothing unknown was left.
class Section {
 public:
  Section(const toml::table& table, std::string prefix, const std::string& origin)
      : table_(table), prefix_(std::move(prefix)), origin_(origin) {}

  std::string key(const std::string& name) const { return prefix_.empty() ? name : prefix_ + "." + name; }

  const toml::node* node(const std::string& name) {
    seen_.insert(name);
    return table_.get(name);
  }
  std::optional<std::string> str(const std::string& name) {
    const auto* n = node(name);
    if (!n) return std::nullopt;
    if (!n->is_string()) fail(origin_, key(name), "must be a string", &n->source());
    return n->as_string()->get();
  }
  std::optional<bool> boolean(const std::string& name) {
    const auto* n = node(name);
    if (!n) return std::nullopt;
    if (!n->is_boolean()) fail(origin_, key(name), "must be true or false", &n->source());
    return n->as_boolean()->get();
  }
  std::optional<std::int64_t> integer(const std::string& name, std::int64_t lo, std::int64_t hi) {
    const auto* n = node(name);
    if (!n) return std::nullopt;
    if (!n->is_integer()) fail(origin_, key(name), "must be an integer", &n->source());
    const auto v = n->as_integer()->get();
    if (v < lo || v > hi) fail(origin_, key(name), fmt::format("{} is outside {}..{}", v, lo, hi), &n->source());
    return v;
  }
  const toml::table* table(const std::string& name) {
    const auto* n = node(name);
    if (!n) return nullptr;
    if (!n->is_table()) fail(origin_, key(name), "must be a table", &n->source());
    return n->as_table();
  }
  void refuse_unknown() const {
    for (const auto& [k, v] : table_) {
      const std::string name(k.str());
      if (!seen_.contains(name)) fail(origin_, key(name), "unknown key", &v.source());
    }
  }
  const std::string& origin() const { return origin_; }

 private:
  const toml::table& table_;
  std::string prefix_;
  const std::string& origin_;
  std::set<std::string> seen_;
};

void read_server(Section s, Config& c) {
  if (auto v = s.str("name")) c.server_name = *v;
  if (auto v = s.str("log_level")) {
    static const std::set<std::string> levels{"trace", "debug", "info", "warn", "error", "critical", "off"};
    if (!levels.contains(*v)) fail(s.origin(), s.key("log_level"), fmt::format("'{}' is not one of trace, debug, info, warn, error, critical, off", *v));
    c.log_level = *v;
  }
  if (auto v = s.integer("max_clients", 1, 100000)) c.max_clients = static_cast<std::uint32_t>(*v);
  if (auto v = s.integer("max_message_bytes", 1024, 1 << 20)) c.max_message_bytes = static_cast<std::uint32_t>(*v);
  if (auto v = s.integer("send_buffer_bytes", 0, 64 << 20)) c.send_buffer_bytes = static_cast<std::uint32_t>(*v);
  if (auto v = s.integer("delivery_threads", 0, 64)) c.delivery_threads = static_cast<std::uint32_t>(*v);
  if (auto v = s.boolean("io_uring")) c.io_uring = *v;
  if (auto v = s.integer("slow_client_grace_ms", 100, 3600000)) c.slow_client_grace_ms = static_cast<std::uint32_t>(*v);
  if (auto v = s.integer("frame_timeout_ms", 100, 600000)) c.frame_timeout_ms = static_cast<std::uint32_t>(*v);
  const auto token = s.str("token");
  const auto token_file = s.str("token_file");
  if (token && token_file) fail(s.origin(), s.key("token_file"), "set token or token_file, not both");
  if (token) c.token = *token;
  if (token_file) {
    std::ifstream in(*token_file);
    if (!in) fail(s.origin(), s.key("token_file"), fmt::format("cannot read {}", *token_file));
    std::getline(in, c.token);
    if (c.token.empty()) fail(s.origin(), s.key("token_file"), fmt::format("{} has an empty first line", *token_file));
  }
  if (c.token.size() > 1024) fail(s.origin(), s.key(token ? "token" : "token_file"), "longer than 1024 bytes");
  s.refuse_unknown();
}

std::uint32_t parse_mode(const std::string& origin, const std::string& key, const std::string& text) {
  std::uint32_t mode = 0;
  if (text.empty() || text.size() > 4) fail(origin, key, fmt::format("'{}' is not an octal mode like \"0660\"", text));
  for (char ch : text) {
    if (ch < '0' || ch > '7') fail(origin, key, fmt::format("'{}' is not an octal mode like \"0660\"", text));
    mode = mode * 8 + static_cast<std::uint32_t>(ch - '0');
  }
  return mode;
}

void read_listen(Section s, Config& c) {
  if (const auto* u = s.table("unix")) {
    Section us(*u, s.key("unix"), s.origin());
    if (auto v = us.boolean("enabled")) c.unix_listener.enabled = *v;
    if (auto v = us.str("path")) {
      if (v->empty() || (*v)[0] != '/') fail(s.origin(), us.key("path"), "must be an absolute path");
      if (v->size() >= 108) fail(s.origin(), us.key("path"), "longer than a Unix socket path may be (107)");
      c.unix_listener.path = *v;
    }
    if (auto v = us.str("mode")) c.unix_listener.mode = parse_mode(s.origin(), us.key("mode"), *v);
    if (auto v = us.str("group")) c.unix_listener.group = *v;
    us.refuse_unknown();
  }
  if (const auto* t = s.table("tcp")) {
    Section ts(*t, s.key("tcp"), s.origin());
    if (auto v = ts.boolean("enabled")) c.tcp_listener.enabled = *v;
    if (auto v = ts.str("address")) c.tcp_listener.address = *v;
    if (auto v = ts.integer("port", 0, 65535)) c.tcp_listener.port = static_cast<std::uint16_t>(*v);
    if (auto v = ts.boolean("allow_remote")) c.tcp_listener.allow_remote = *v;
    ts.refuse_unknown();
    in6_addr a6{};
    in_addr a4{};
    if (inet_pton(AF_INET, c.tcp_listener.address.c_str(), &a4) != 1 &&
        inet_pton(AF_INET6, c.tcp_listener.address.c_str(), &a6) != 1) {
      fail(s.origin(), ts.key("address"), fmt::format("'{}' is not an IPv4 or IPv6 address", c.tcp_listener.address));
    }
    if (c.tcp_listener.enabled && !c.tcp_listener.allow_remote && !is_loopback_address(c.tcp_listener.address)) {
      fail(s.origin(), ts.key("address"),
           fmt::format("'{}' is not a loopback address; set listen.tcp.allow_remote = true to serve other hosts",
                       c.tcp_listener.address));
    }
  }
  s.refuse_unknown();
}

void read_queue(Section s, Config& c) {
  if (auto v = s.str("policy")) {
    if (*v == "latest_only") c.queue.policy = QueuePolicy::latest_only;
    else if (*v == "queue_drop_oldest") c.queue.policy = QueuePolicy::queue_drop_oldest;
    else if (*v == "disconnect_when_slow") c.queue.policy = QueuePolicy::disconnect_when_slow;
    else fail(s.origin(), s.key("policy"), fmt::format("'{}' is not latest_only, queue_drop_oldest or disconnect_when_slow", *v));
  }
  if (auto v = s.integer("max_size", 1, 1 << 20)) c.queue.max_size = static_cast<std::uint32_t>(*v);
  if (auto v = s.integer("size", 1, 1 << 20)) c.queue.size = static_cast<std::uint32_t>(*v);
  if (c.queue.size > c.queue.max_size) {
    fail(s.origin(), s.key("size"), fmt::format("{} is over queue.max_size ({})", c.queue.size, c.queue.max_size));
  }
  s.refuse_unknown();
}

void read_files(Section s, Config& c) {
  if (auto v = s.str("tree")) c.tree_path = *v;
  if (auto v = s.str("clips_dir")) {  // the old name of recorder.clips_dir: the same rule
    if (v->empty() || (*v)[0] != '/') fail(s.origin(), s.key("clips_dir"), "must be an absolute path");
    c.clips_dir = *v;
  }
  if (auto v = s.str("subject")) c.subject_path = *v;
  s.refuse_unknown();
}

void read_recorder(Section s, Config& c, bool files_clips_dir) {
  if (auto v = s.str("clips_dir")) {
    if (files_clips_dir) fail(s.origin(), s.key("clips_dir"), "set recorder.clips_dir or files.clips_dir (its old name), not both");
    if (v->empty() || (*v)[0] != '/') fail(s.origin(), s.key("clips_dir"), "must be an absolute path");
    c.clips_dir = *v;
  }
  s.refuse_unknown();
}

std::uint16_t parse_hex16(const std::string& origin, const std::string& key, const std::string& text) {
  if (text.size() != 4 || text.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos) {
    fail(origin, key, fmt::format("'{}' is not 4 hex digits", text));
  }
  return static_cast<std::uint16_t>(std::stoul(text, nullptr, 16));
}

// "0x300/0x7F0" or "0x300" (mask: every id bit); an id over 0x7FF or written with 8 hex digits is extended.
DeviceConfig::CanFilter parse_can_filter(const std::string& origin, const std::string& key, const std::string& text) {
  const auto bad = [&] { fail(origin, key, fmt::format("'{}' is not ID or ID/MASK in hex, like \"0x300/0x7F0\"", text)); };
  const auto hex = [&](std::string t, std::size_t* digits) -> std::uint32_t {
    if (t.rfind("0x", 0) == 0 || t.rfind("0X", 0) == 0) t = t.substr(2);
    if (t.empty() || t.size() > 8 || t.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos) bad();
    *digits = t.size();
    return static_cast<std::uint32_t>(std::stoul(t, nullptr, 16));
  };
  DeviceConfig::CanFilter f;
  const auto slash = text.find('/');
  std::size_t digits = 0, mask_digits = 0;
  f.id = hex(text.substr(0, slash), &digits);
  f.extended = digits == 8 || f.id > 0x7FF;
  if (f.id > 0x1FFFFFFF) fail(origin, key, fmt::format("'{}': id over 29 bits", text));
  f.mask = f.extended ? 0x1FFFFFFF : 0x7FF;
  if (slash != std::string::npos) f.mask = hex(text.substr(slash + 1), &mask_digits);
  return f;
}

// transport, can_interface, can_filters, can_base_id, can_channels.
void read_can(Section& s, DeviceConfig& d) {
  if (auto v = s.str("can_interface")) d.can_interface = *v;
  const auto transport = s.str("transport");
  d.transport = transport ? *transport : (d.can_interface.empty() ? "serial" : "can");
  if (d.transport != "serial" && d.transport != "can") {
    fail(s.origin(), s.key("transport"), fmt::format("'{}' is not serial or can", d.transport));
  }
  if (d.transport == "can" && d.can_interface.empty()) fail(s.origin(), s.key("can_interface"), "is required with transport = \"can\"");
  if (d.transport == "serial" && !d.can_interface.empty()) fail(s.origin(), s.key("can_interface"), "only applies with transport = \"can\"");
  if (const auto* n = s.node("can_filters")) {
    if (d.transport != "can") fail(s.origin(), s.key("can_filters"), "only applies with transport = \"can\"", &n->source());
    if (!n->is_array()) fail(s.origin(), s.key("can_filters"), "must be an array of strings like [\"0x300/0x7F0\"]", &n->source());
    std::size_t i = 0;
    for (const auto& e : *n->as_array()) {
      const std::string key = fmt::format("{}[{}]", s.key("can_filters"), i++);
      if (!e.is_string()) fail(s.origin(), key, "must be a string like \"0x300/0x7F0\"", &e.source());
      d.can_filters.push_back(parse_can_filter(s.origin(), key, e.as_string()->get()));
    }
  }
  if (auto v = s.integer("can_base_id", 0, 0x7FF)) d.can_base_id = static_cast<std::uint32_t>(*v);
  if (auto v = s.integer("can_channels", 1, 48)) d.can_channels = static_cast<std::uint32_t>(*v);
}

DeviceConfig read_device(Section s) {
  DeviceConfig d;
  const auto name = s.str("name");
  if (!name || name->empty()) fail(s.origin(), s.key("name"), "is required");
  d.name = *name;
  const auto kind = s.str("kind");
  if (!kind) fail(s.origin(), s.key("kind"), "is required (cyberglove | gypsy)");
  if (*kind != "cyberglove" && *kind != "gypsy") fail(s.origin(), s.key("kind"), fmt::format("'{}' is not cyberglove or gypsy", *kind));
  d.kind = *kind;
  if (auto v = s.str("path")) d.path = *v;
  if (auto v = s.str("udev_symlink")) {
    if (v->empty() || (*v)[0] == '/' || v->find("..") != std::string::npos) {
      fail(s.origin(), s.key("udev_symlink"), "must be a name relative to /dev, like graspd/cyberglove");
    }
    d.udev_symlink = *v;
  }
  if (auto v = s.str("usb")) {
    const auto colon = v->find(':');
    if (colon == std::string::npos) fail(s.origin(), s.key("usb"), fmt::format("'{}' is not VID:PID like 0403:6001", *v));
    d.usb_vid = parse_hex16(s.origin(), s.key("usb"), v->substr(0, colon));
    d.usb_pid = parse_hex16(s.origin(), s.key("usb"), v->substr(colon + 1));
  }
  if (auto v = s.str("serial")) d.usb_serial = *v;
  if (auto v = s.integer("baud", 1200, 4000000)) d.baud = static_cast<std::uint32_t>(*v);
  if (const auto* n = s.node("rate_hz")) {
    const auto v = n->value<double>();  // an integer or a float
    if (!v || *v < 1.0 || *v > 120.0) fail(s.origin(), s.key("rate_hz"), "must be a number of Hz in 1..120", &n->source());
    if (d.kind != "cyberglove") fail(s.origin(), s.key("rate_hz"), "only the cyberglove's rate is set by graspd", &n->source());
    d.rate_hz = *v;
  }
  read_can(s, d);
  const int ways = int(!d.path.empty()) + int(!d.udev_symlink.empty()) + int(d.usb_vid.has_value()) + int(!d.can_interface.empty());
  if (ways != 1) fail(s.origin(), s.key("path"), "set exactly one of path, udev_symlink, usb (with serial), can_interface");
  if (d.usb_vid && d.usb_serial.empty()) {
    fail(s.origin(), s.key("serial"), "is required with usb: a bridge's VID:PID alone also matches unrelated adapters");
  }
  if (!d.usb_vid && !d.usb_serial.empty()) fail(s.origin(), s.key("serial"), "only applies with usb");
  if (!d.can_interface.empty() && d.kind != "gypsy") fail(s.origin(), s.key("can_interface"), "only the gypsy speaks CAN");
  s.refuse_unknown();
  return d;
}


// [mqtt] (docs/mqtt.md). The rig names its topics, so it takes only characters that are plain in a topic level.
void read_mqtt(Section s, Config& c) {
  auto& m = c.mqtt;
  if (auto v = s.boolean("enabled")) m.enabled = *v;
  if (auto v = s.str("host")) {
    if (v->empty()) fail(s.origin(), s.key("host"), "must not be empty");
    m.host = *v;
  }
  if (auto v = s.integer("port", 1, 65535)) m.port = static_cast<std::uint16_t>(*v);
  if (auto v = s.str("rig")) {
    if (v->empty() || v->size() > 64 ||
        v->find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.") != std::string::npos) {
      fail(s.origin(), s.key("rig"), fmt::format("'{}' is not 1..64 of letters, digits, '_', '-', '.' (it is a topic level: graspd/<rig>/...)", *v));
    }
    m.rig = *v;
  }
  if (auto v = s.str("client_id")) {
    if (v->empty() || v->size() > 256) fail(s.origin(), s.key("client_id"), "must be 1..256 bytes (leave it out for graspd-<rig>)");
    m.client_id = *v;
  }
  if (auto v = s.integer("keepalive_s", 5, 3600)) m.keepalive_s = static_cast<std::uint32_t>(*v);
  if (auto v = s.integer("queue_size", 16, 1 << 20)) m.queue_size = static_cast<std::uint32_t>(*v);
  if (auto v = s.str("username")) {
    if (v->empty()) fail(s.origin(), s.key("username"), "must not be empty (leave it out to connect anonymously)");
    m.username = *v;
  }
  if (auto v = s.str("password_file")) {
    if (m.username.empty()) fail(s.origin(), s.key("password_file"), "needs mqtt.username");
    std::ifstream in(*v);
    if (!in) fail(s.origin(), s.key("password_file"), fmt::format("cannot read {}", *v));
    std::getline(in, m.password);
    if (m.password.empty()) fail(s.origin(), s.key("password_file"), fmt::format("{} has an empty first line", *v));
    m.password_file = *v;
  }
  const auto readable = [&](const char* key, std::string& into) {
    if (auto v = s.str(key)) {
      if (!std::ifstream(*v)) fail(s.origin(), s.key(key), fmt::format("cannot read {}", *v));
      into = *v;
    }
  };
  readable("tls_ca", m.tls_ca);
  readable("tls_cert", m.tls_cert);
  readable("tls_key", m.tls_key);
  if (m.tls_cert.empty() != m.tls_key.empty()) {
    fail(s.origin(), s.key(m.tls_cert.empty() ? "tls_cert" : "tls_key"), "set tls_cert and tls_key together");
  }
  if (!m.tls_cert.empty() && m.tls_ca.empty()) fail(s.origin(), s.key("tls_ca"), "is required with tls_cert and tls_key");
  if (m.enabled && m.rig.empty()) fail(s.origin(), s.key("rig"), "is required with mqtt.enabled = true (it names the topics graspd/<rig>/...)");
  s.refuse_unknown();
}

}  // namespace

namespace {

bool group_exists(const std::string& name) {
  std::vector<char> buf(16384);
  group g{};
  group* found = nullptr;
  return ::getgrnam_r(name.c_str(), &g, buf.data(), buf.size(), &found) == 0 && found != nullptr;
}

}  // namespace

std::vector<std::string> config_warnings(const Config& c) {
  std::vector<std::string> out;
  if (c.subject_path.empty() && !c.devices.empty()) {
    std::string names;
    for (const auto& d : c.devices) names += fmt::format("{}'{}' ({})", names.empty() ? "" : ", ", d.name, d.selector());
    out.push_back(fmt::format("files.subject is not set, so the device pipeline does not run and the configured "
                              "device(s) {} will not be opened; set files.subject to the subject file to open them",
                              names));
  }
  if (c.subject_path.empty() && !c.tree_path.empty()) {
    out.push_back(fmt::format("files.subject is not set, so files.tree ({}) will not be loaded; set files.subject "
                              "to run the device pipeline with it",
                              c.tree_path));
  }
  const auto& u = c.unix_listener;
  if (u.enabled && !u.group.empty() && u.group != UnixListenerConfig{}.group && !group_exists(u.group)) {
    out.push_back(fmt::format("listen.unix.group: there is no group '{}' on this host; the socket {} keeps the "
                              "process's group",
                              u.group, u.path));
  }
  const auto& m = c.mqtt;
  if (m.enabled && !m.password_file.empty() && m.tls_ca.empty() && !is_loopback_address(m.host)) {
    out.push_back(fmt::format("mqtt.password_file: the password goes to {}:{} in clear text; set mqtt.tls_ca (and a "
                              "TLS listener on the broker) to encrypt it",
                              m.host, m.port));
  }
  return out;
}

const char* to_string(QueuePolicy policy) {
  switch (policy) {
    case QueuePolicy::latest_only: return "latest_only";
    case QueuePolicy::queue_drop_oldest: return "queue_drop_oldest";
    case QueuePolicy::disconnect_when_slow: return "disconnect_when_slow";
  }
  return "?";
}

bool is_loopback_address(const std::string& address) {
  in_addr a4{};
  if (inet_pton(AF_INET, address.c_str(), &a4) == 1) return (ntohl(a4.s_addr) >> 24) == 127;
  in6_addr a6{};
  if (inet_pton(AF_INET6, address.c_str(), &a6) == 1) return IN6_IS_ADDR_LOOPBACK(&a6);
  return address == "localhost";
}

Config parse_config(const std::string& text, const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}:{}: {}", origin, e.source().begin.line, e.source().begin.column, e.description()));
  }
  Config c;
  Section top(root, "", origin);
  if (const auto* t = top.table("server")) read_server(Section(*t, "server", origin), c);
  if (const auto* t = top.table("listen")) read_listen(Section(*t, "listen", origin), c);
  if (const auto* t = top.table("queue")) read_queue(Section(*t, "queue", origin), c);
  const auto* files = top.table("files");
  if (files) read_files(Section(*files, "files", origin), c);
  if (const auto* t = top.table("recorder")) {
    read_recorder(Section(*t, "recorder", origin), c, files && files->contains("clips_dir"));
  }
  if (const auto* t = top.table("mqtt")) read_mqtt(Section(*t, "mqtt", origin), c);
  if (const auto* n = top.node("device")) {
    if (!n->is_array_of_tables()) fail(origin, "device", "must be an array of tables ([[device]])", &n->source());
    std::set<std::string> names;
    std::size_t i = 0;
    for (const auto& e : *n->as_array()) {
      auto d = read_device(Section(*e.as_table(), fmt::format("device[{}]", i++), origin));
      if (!names.insert(d.name).second) fail(origin, fmt::format("device[{}].name", i - 1), fmt::format("'{}' is used twice", d.name));
      c.devices.push_back(std::move(d));
    }
  }
  top.refuse_unknown();
  return c;
}

Config load_config(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(fmt::format("{}: cannot open the configuration file", path.string()));
  std::ostringstream text;
  text << in.rdbuf();
  return parse_config(text.str(), path.string());
}

}  // namespace graspd::daemon
