// The MQTT publisher (see publisher.hpp): the sink's callbacks, libmosquitto's, the outage log.
#include "mqtt/publisher.hpp"

#include <mosquitto.h>

#include <cerrno>
#include <cstring>
#include <mutex>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "core/time.hpp"
#include "core/version.hpp"
#include "protocol/framing.hpp"

namespace graspd::mqtt {
namespace v1 = graspd::v1;

namespace {
constexpr unsigned kReconnectDelayS = 1;     // first retry after a lost or refused connection
constexpr unsigned kReconnectDelayMaxS = 2;  // then every 2 s: a broker back is used within 2 s
constexpr const char* kOnline = "true";
constexpr const char* kOffline = "false";

void lib_init() {
  static std::once_flag once;
  std::call_once(once, [] { mosquitto_lib_init(); });
}
}  // namespace

Publisher::Publisher(const MqttConfig& config, PublisherInfo info)
    : config_(config),
      info_(std::move(info)),
      prediction_topic_(topic(config, "prediction")),
      fused_topic_(topic(config, "fused")),
      status_topic_(topic(config, "status")),
      session_topic_(topic(config, "session")),
      online_topic_(topic(config, "online")) {
  for (const auto& name : info_.device_names) {
    v1::DeviceStatus d;
    d.set_device(name);
    devices_.push_back(std::move(d));
  }
}

std::string Publisher::where() const { return fmt::format("{}:{}", config_.host, config_.port); }

unsigned Publisher::streams() const {
  return capture::kPredictions | capture::kLiveFrames | capture::kDeviceStatus | capture::kSessionEvents;
}

// One connection attempt; on success libmosquitto's network thread takes over (its reconnects included).
core::Status Publisher::begin_connect() {
  const int rc = mosquitto_connect_async(mosq_, config_.host.c_str(), config_.port, static_cast<int>(config_.keepalive_s));
  if (rc != MOSQ_ERR_SUCCESS) {
    std::lock_guard lock(mutex_);
    if (!outage_) {
      outage_ = true;
      outage_since_ns_ = core::monotonic_now_ns();
      spdlog::warn("mqtt: cannot reach the broker {}: {}; retrying every {} s, publishing to graspd/{}/ once it is up",
                   where(), rc == MOSQ_ERR_ERRNO ? std::strerror(errno) : mosquitto_strerror(rc), kReconnectDelayMaxS,
                   config_.rig);
    }
    return core::Ok{};
  }
  if (int lrc = mosquitto_loop_start(mosq_); lrc != MOSQ_ERR_SUCCESS) {
    return core::make_error(fmt::format("mqtt: cannot start libmosquitto's network thread: {}", mosquitto_strerror(lrc)));
  }
  network_started_.store(true);
  return core::Ok{};
}

void Publisher::retry_connect() {
  unsigned delay_s = kReconnectDelayS;
  while (!network_started_.load()) {
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, std::chrono::seconds(delay_s), [&] { return released_.load(); });
    lock.unlock();
    if (released_.load()) return;
    delay_s = kReconnectDelayMaxS;
    if (auto st = begin_connect(); !st) {
      spdlog::error("{}", st.error().message);
      return;
    }
  }
}

core::Result<std::unique_ptr<Publisher>> Publisher::start(const MqttConfig& config, PublisherInfo info) {
  lib_init();
  std::unique_ptr<Publisher> p(new Publisher(config, std::move(info)));
  const std::string id = config.client_id.empty() ? "graspd-" + config.rig : config.client_id;
  p->mosq_ = mosquitto_new(id.c_str(), true, p.get());
  if (!p->mosq_) return core::make_error(fmt::format("mqtt.client_id '{}': libmosquitto refused it ({})", id, std::strerror(errno)));
  mosquitto_int_option(p->mosq_, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V311);
  mosquitto_int_option(p->mosq_, MOSQ_OPT_TCP_NODELAY, 1);  // a prediction is one small packet: no Nagle wait
  mosquitto_connect_callback_set(p->mosq_, &Publisher::on_connect);
  mosquitto_disconnect_callback_set(p->mosq_, &Publisher::on_disconnect);
  mosquitto_publish_callback_set(p->mosq_, &Publisher::on_publish);
  mosquitto_reconnect_delay_set(p->mosq_, kReconnectDelayS, kReconnectDelayMaxS, true);
  if (int rc = mosquitto_will_set(p->mosq_, p->online_topic_.c_str(), static_cast<int>(std::strlen(kOffline)), kOffline, 1, true);
      rc != MOSQ_ERR_SUCCESS) {
    return core::make_error(fmt::format("mqtt.rig '{}': the last will on {} is refused: {}", config.rig, p->online_topic_,
                                        mosquitto_strerror(rc)));
  }
  if (!config.username.empty()) {
    if (int rc = mosquitto_username_pw_set(p->mosq_, config.username.c_str(),
                                           config.password_file.empty() ? nullptr : config.password.c_str());
        rc != MOSQ_ERR_SUCCESS) {
      return core::make_error(fmt::format("mqtt.username: {}", mosquitto_strerror(rc)));
    }
  }
  if (!config.tls_ca.empty()) {
    if (int rc = mosquitto_tls_set(p->mosq_, config.tls_ca.c_str(), nullptr,
                                   config.tls_cert.empty() ? nullptr : config.tls_cert.c_str(),
                                   config.tls_key.empty() ? nullptr : config.tls_key.c_str(), nullptr);
        rc != MOSQ_ERR_SUCCESS) {
      return core::make_error(fmt::format("mqtt.tls_ca {} / tls_cert / tls_key: libmosquitto refused them: {}", config.tls_ca,
                                          mosquitto_strerror(rc)));
    }
  }
  // A broker that is not up yet is not an error: a thread of ours tries again until one connect starts, then
  // libmosquitto's network thread runs and reconnects by itself.
  if (auto st = p->begin_connect(); !st) return st.error();
  if (!p->network_started_.load()) p->retry_thread_ = std::thread([raw = p.get()] { raw->retry_connect(); });
  return p;
}

void Publisher::release() {
  released_.store(true);
  std::lock_guard lock(mutex_);
  changed_.notify_all();
}

Publisher::~Publisher() {
  release();
  if (retry_thread_.joinable()) retry_thread_.join();
  if (!mosq_) return;
  const bool was_connected = connected_.load();
  if (was_connected) {
    int mid = 0;
    if (mosquitto_publish(mosq_, &mid, online_topic_.c_str(), static_cast<int>(std::strlen(kOffline)), kOffline, 1, true) ==
        MOSQ_ERR_SUCCESS) {
      std::unique_lock lock(mutex_);
      goodbye_mid_ = mid;
      changed_.wait_for(lock, std::chrono::seconds(1), [&] { return goodbye_sent_ || !connected_.load(); });
    }
    mosquitto_disconnect(mosq_);
  }
  if (network_started_.load()) mosquitto_loop_stop(mosq_, !was_connected);  // forced: no disconnect ends its retries
  mosquitto_destroy(mosq_);
}

void Publisher::set_queue_status(std::function<std::optional<v1::SinkStatus>()> status) {
  std::lock_guard lock(mutex_);
  queue_status_ = std::move(status);
}

void Publisher::on_connect(mosquitto* m, void* self, int rc) {
  auto* p = static_cast<Publisher*>(self);
  {
    std::lock_guard lock(p->mutex_);
    if (rc != 0) {
      if (!p->outage_) {
        p->outage_ = true;
        p->outage_since_ns_ = core::monotonic_now_ns();
        spdlog::warn("mqtt: the broker {} refused graspd/{}: {}; retrying every {} s", p->where(), p->config_.rig,
                     mosquitto_connack_string(rc), kReconnectDelayMaxS);
      }
      return;
    }
    mosquitto_publish(m, nullptr, p->online_topic_.c_str(), static_cast<int>(std::strlen(kOnline)), kOnline, 1, true);
    p->connected_.store(true);
    const auto n = ++p->connects_;
    if (p->outage_) {
      const double s = static_cast<double>(core::monotonic_now_ns() - p->outage_since_ns_) * 1e-9;
      const std::uint64_t dropped = p->queue_status_ ? p->queue_status_().value_or(v1::SinkStatus{}).dropped() : 0;
      spdlog::info("mqtt: connected to the broker {} after {:.1f} s away; {} event(s) dropped meanwhile", p->where(), s,
                   dropped - p->dropped_at_outage_);
      p->outage_ = false;
    } else if (n == 1) {
      spdlog::info("mqtt: connected to the broker {}, publishing to graspd/{}/", p->where(), p->config_.rig);
    }
    p->changed_.notify_all();
  }
  p->send_status();  // a restarted broker without persistence has lost the retained one
}

void Publisher::on_disconnect(mosquitto*, void* self, int rc) {
  auto* p = static_cast<Publisher*>(self);
  std::lock_guard lock(p->mutex_);
  p->connected_.store(false);
  if (rc != 0 && !p->outage_) {  // rc 0: our own disconnect
    p->outage_ = true;
    p->outage_since_ns_ = core::monotonic_now_ns();
    p->dropped_at_outage_ = p->queue_status_ ? p->queue_status_().value_or(v1::SinkStatus{}).dropped() : 0;
    spdlog::warn("mqtt: lost the broker {} ({}); retrying every {} s, holding the newest {} events meanwhile", p->where(),
                 mosquitto_strerror(rc), kReconnectDelayMaxS, p->config_.queue_size);
  }
  p->changed_.notify_all();
}

void Publisher::on_publish(mosquitto*, void* self, int mid) {
  auto* p = static_cast<Publisher*>(self);
  std::lock_guard lock(p->mutex_);
  if (mid == p->goodbye_mid_) {
    p->goodbye_sent_ = true;
    p->changed_.notify_all();
  }
}

bool Publisher::wait_connected() {
  if (connected_.load()) return true;
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return connected_.load() || released_.load(); });
  return connected_.load();
}

void Publisher::send(const std::string& topic_name, int qos, const std::string& payload) {
  taken_.fetch_add(1);
  if (!wait_connected()) {
    unsent_.fetch_add(1);
    return;
  }
  const int rc = mosquitto_publish(mosq_, nullptr, topic_name.c_str(), static_cast<int>(payload.size()), payload.data(), qos, false);
  if (rc == MOSQ_ERR_SUCCESS) {
    published_.fetch_add(1);
  } else {
    unsent_.fetch_add(1);  // the connection was lost again meanwhile
  }
}

void Publisher::on_prediction(const v1::Prediction& prediction) { send(prediction_topic_, 0, prediction.SerializeAsString()); }

void Publisher::on_live_frame(const v1::FusedFrame& frame) { send(fused_topic_, 0, frame.SerializeAsString()); }

void Publisher::on_session_event(const v1::SessionEvent& event) { send(session_topic_, 1, event.SerializeAsString()); }

// Never waits for the broker: the table keeps each device's latest, published again at the next connect.
void Publisher::on_device_status(const v1::DeviceStatus& status) {
  {
    std::lock_guard lock(mutex_);
    bool found = false;
    for (auto& d : devices_) {
      if (d.device() == status.device()) {
        d = status;
        found = true;
        break;
      }
    }
    if (!found) devices_.push_back(status);  // a device the configuration did not name follows the others
  }
  if (connected_.load()) send_status();
}

v1::MqttCounters Publisher::counters() const {
  v1::MqttCounters c;
  c.set_queued(taken_.load());
  c.set_published(published_.load());
  c.set_unsent(unsent_.load());
  c.set_connects(connects_.load());
  std::function<std::optional<v1::SinkStatus>()> status;
  {
    std::lock_guard lock(mutex_);
    status = queue_status_;
  }
  if (status) {
    if (auto q = status()) {
      c.set_dropped(q->dropped());
      c.set_waiting(q->waiting());
    }
  }
  return c;
}

void Publisher::send_status() {
  v1::RigStatus s;
  s.set_topics_version(1);
  s.set_protocol_version(protocol::kProtocolVersion);
  s.set_rig(config_.rig);
  s.set_server_name(info_.server_name);
  s.set_server_version(core::kVersion);
  s.set_t_ns(core::monotonic_now_ns());
  {
    std::lock_guard lock(mutex_);
    for (const auto& d : devices_) *s.add_devices() = d;
  }
  *s.mutable_mqtt() = counters();
  const auto payload = s.SerializeAsString();
  mosquitto_publish(mosq_, nullptr, status_topic_.c_str(), static_cast<int>(payload.size()), payload.data(), 1, true);
}

}  // namespace graspd::mqtt
