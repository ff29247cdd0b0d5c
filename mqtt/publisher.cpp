// The MQTT publisher (see publisher.hpp): the queue's thread, libmosquitto's callbacks, the outage log.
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
      online_topic_(topic(config, "online")),
      queue_(config.queue_size) {
  for (const auto& name : info_.device_names) {
    v1::DeviceStatus d;
    d.set_device(name);
    devices_.push_back(std::move(d));
  }
}

std::string Publisher::where() const { return fmt::format("{}:{}", config_.host, config_.port); }

// One connection attempt; on success libmosquitto's network thread takes over (its reconnects included).
core::Status Publisher::begin_connect() {
  const int rc = mosquitto_connect_async(mosq_, config_.host.c_str(), config_.port, static_cast<int>(config_.keepalive_s));
  if (rc != MOSQ_ERR_SUCCESS) {
    std::lock_guard lock(mutex_);
    if (!outage_) {
      outage_ = true;
      outage_since_ns_ = core::monotonic_now_ns();
      dropped_at_outage_ = queue_.dropped();
      spdlog::warn("mqtt: cannot reach the broker {}: {}; retrying every {} s, publishing to graspd/{}/ once it is up",
                   where(), rc == MOSQ_ERR_ERRNO ? std::strerror(errno) : mosquitto_strerror(rc), kReconnectDelayMaxS,
                   config_.rig);
    }
    return core::Ok{};
  }
  if (int lrc = mosquitto_loop_start(mosq_); lrc != MOSQ_ERR_SUCCESS) {
    return core::make_error(fmt::format("mqtt: cannot start libmosquitto's network thread: {}", mosquitto_strerror(lrc)));
  }
  network_started_ = true;
  return core::Ok{};
}

core::Result<std::unique_ptr<Publisher>> Publisher::start(const MqttConfig& config, PublisherInfo info) {
  lib_init();
  std::unique_ptr<Publisher> p(new Publisher(config, std::move(info)));
  const std::string id = config.client_id.empty() ? "graspd-" + config.rig : config.client_id;
  p->mosq_ = mosquitto_new(id.c_str(), true, p.get());
  if (!p->mosq_) return core::make_error(fmt::format("mqtt.client_id '{}': libmosquitto refused it ({})", id, std::strerror(errno)));
  mosquitto_int_option(p->mosq_, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V311);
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
  // A broker that is not up yet is not an error: the publisher's thread tries again until one connect starts,
  // then libmosquitto's network thread runs and reconnects by itself.
  if (auto st = p->begin_connect(); !st) return st.error();
  p->thread_ = std::thread([raw = p.get()] { raw->run(); });
  return p;
}

Publisher::~Publisher() {
  stop_.store(true);
  queue_.close();
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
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
  if (network_started_) mosquitto_loop_stop(mosq_, !was_connected);  // forced: no disconnect ends its retries
  mosquitto_destroy(mosq_);
}

void Publisher::on_connect(mosquitto* m, void* self, int rc) {
  auto* p = static_cast<Publisher*>(self);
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
  p->status_dirty_.store(true);
  const auto n = ++p->connects_;
  if (p->outage_) {
    const double s = static_cast<double>(core::monotonic_now_ns() - p->outage_since_ns_) * 1e-9;
    spdlog::info("mqtt: connected to the broker {} after {:.1f} s away; {} event(s) dropped meanwhile", p->where(), s,
                 p->queue_.dropped() - p->dropped_at_outage_);
    p->outage_ = false;
  } else if (n == 1) {
    spdlog::info("mqtt: connected to the broker {}, publishing to graspd/{}/", p->where(), p->config_.rig);
  }
  p->changed_.notify_all();
}

void Publisher::on_disconnect(mosquitto*, void* self, int rc) {
  auto* p = static_cast<Publisher*>(self);
  std::lock_guard lock(p->mutex_);
  p->connected_.store(false);
  if (rc != 0 && !p->outage_) {  // rc 0: our own disconnect
    p->outage_ = true;
    p->outage_since_ns_ = core::monotonic_now_ns();
    p->dropped_at_outage_ = p->queue_.dropped();
    spdlog::warn("mqtt: lost the broker {} ({}); retrying every {} s, holding the newest {} events meanwhile", p->where(),
                 mosquitto_strerror(rc), kReconnectDelayMaxS, p->queue_.capacity());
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

void Publisher::publish(const v1::Prediction& prediction) {
  queue_.push(Event{&prediction_topic_, 0, prediction.SerializeAsString()});
}

void Publisher::publish(const v1::FusedFrame& frame) { queue_.push(Event{&fused_topic_, 0, frame.SerializeAsString()}); }

void Publisher::publish(const v1::SessionEvent& event) {
  queue_.push(Event{&session_topic_, 1, event.SerializeAsString()});
}

void Publisher::publish(const v1::DeviceStatus& status) {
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
  status_dirty_.store(true);
  changed_.notify_all();
}

v1::MqttCounters Publisher::counters() const {
  v1::MqttCounters c;
  c.set_queued(queue_.pushed());
  c.set_published(published_.load());
  c.set_dropped(queue_.dropped());
  c.set_unsent(unsent_.load());
  c.set_connects(connects_.load());
  c.set_waiting(static_cast<std::uint32_t>(queue_.size()));
  return c;
}

void Publisher::send(const Event& e) {
  const int rc = mosquitto_publish(mosq_, nullptr, e.topic->c_str(), static_cast<int>(e.payload.size()), e.payload.data(),
                                   e.qos, false);
  if (rc == MOSQ_ERR_SUCCESS) {
    published_.fetch_add(1);
  } else {
    unsent_.fetch_add(1);
  }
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
  const int rc = mosquitto_publish(mosq_, nullptr, status_topic_.c_str(), static_cast<int>(payload.size()), payload.data(), 1, true);
  if (rc != MOSQ_ERR_SUCCESS) status_dirty_.store(true);  // again at the next connect
}

void Publisher::run() {
  unsigned delay_s = kReconnectDelayS;
  while (!stop_.load()) {
    if (!network_started_) {
      std::unique_lock lock(mutex_);
      changed_.wait_for(lock, std::chrono::seconds(delay_s), [&] { return stop_.load(); });
      lock.unlock();
      delay_s = kReconnectDelayMaxS;
      if (stop_.load()) break;
      if (auto st = begin_connect(); !st) spdlog::error("{}", st.error().message);
      continue;
    }
    if (!connected_.load()) {
      // The queue keeps the newest events (dropping the oldest) until the broker is back.
      std::unique_lock lock(mutex_);
      changed_.wait_for(lock, std::chrono::milliseconds(100), [&] { return stop_.load() || connected_.load(); });
      continue;
    }
    if (status_dirty_.exchange(false)) send_status();
    if (auto e = queue_.pop(std::chrono::milliseconds(50))) send(*e);
  }
}

}  // namespace graspd::mqtt
