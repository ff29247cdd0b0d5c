// The MQTT publisher: graspd's rig on a broker (docs/mqtt.md). A queued sink of the capture pipeline
// (capture/sink.hpp, named "mqtt" in ServerStatus.sinks): graspd/<rig>/prediction and fused (QoS 0), session
// (QoS 1), status (RigStatus, retained, QoS 1) and online ("true" at connect, retained; the retained last will
// "false" when graspd dies without a goodbye).
//
// It never blocks the devices: the sink's bounded queue (mqtt.queue_size) takes every event and drops the oldest
// when full, counted. The sink's thread hands events to libmosquitto, whose network thread
// (mosquitto_loop_start) writes them. While the broker is down or away that thread waits for the connection, so
// the queue holds the newest events; libmosquitto reconnects (1 s, then every 2 s) and each outage is logged
// once, at its start and at its end. Without a capture pipeline (no files.subject) graspd still connects and
// publishes online and a status with no devices.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "capture/sink.hpp"
#include "core/result.hpp"
#include "graspd/v1/mqtt.pb.h"
#include "mqtt/config.hpp"

struct mosquitto;

namespace graspd::mqtt {

struct PublisherInfo {
  std::string server_name;                // RigStatus.server_name
  std::vector<std::string> device_names;  // RigStatus.devices' order (others follow as they appear)
};

class Publisher final : public capture::Sink {
 public:
  // Starts the connection (a broker that is not there yet is retried, not an error); an error for a
  // configuration libmosquitto refuses (TLS files, client id), naming the key.
  static core::Result<std::unique_ptr<Publisher>> start(const MqttConfig& config, PublisherInfo info);
  // Publishes online = false (retained), waits up to 1 s for it to leave, disconnects.
  ~Publisher() override;
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  // How to attach it: queued, mqtt.queue_size events.
  capture::SinkOptions sink_options() const { return {true, config_.queue_size, 0}; }
  // The sink's queue as the SinkSet reports it (dropped, waiting), for RigStatus; set once attached.
  void set_queue_status(std::function<std::optional<graspd::v1::SinkStatus>()> status);
  // From now on an event that finds no connection is counted unsent at once instead of waiting for the broker,
  // so that the capture can drain its sinks and stop. Call before the capture ends.
  void release();

  // capture::Sink (the sink's thread).
  std::string_view name() const override { return "mqtt"; }
  unsigned streams() const override;
  void on_prediction(const graspd::v1::Prediction& prediction) override;
  void on_live_frame(const graspd::v1::FusedFrame& frame) override;
  void on_device_status(const graspd::v1::DeviceStatus& status) override;
  void on_session_event(const graspd::v1::SessionEvent& event) override;

  graspd::v1::MqttCounters counters() const;
  bool connected() const { return connected_.load(); }

 private:
  Publisher(const MqttConfig& config, PublisherInfo info);
  core::Status begin_connect();
  void retry_connect();  // until begin_connect() starts libmosquitto's thread or release()
  bool wait_connected(); // false: released (or stopping) without a connection
  void send(const std::string& topic, int qos, const std::string& payload);
  void send_status();
  std::string where() const;  // "host:port"
  static void on_connect(mosquitto* m, void* self, int rc);
  static void on_disconnect(mosquitto* m, void* self, int rc);
  static void on_publish(mosquitto* m, void* self, int mid);

  const MqttConfig config_;
  const PublisherInfo info_;
  const std::string prediction_topic_, fused_topic_, status_topic_, session_topic_, online_topic_;
  mosquitto* mosq_ = nullptr;

  std::atomic<bool> connected_{false};
  std::atomic<bool> released_{false};
  std::atomic<bool> network_started_{false};  // libmosquitto's thread runs
  std::atomic<std::uint64_t> taken_{0}, published_{0}, unsent_{0};
  std::atomic<std::uint32_t> connects_{0};

  mutable std::mutex mutex_;  // the device table, the queue status, the outage log state, the goodbye's mid
  std::condition_variable changed_;
  std::vector<graspd::v1::DeviceStatus> devices_;
  std::function<std::optional<graspd::v1::SinkStatus>()> queue_status_;
  bool outage_ = false;  // logged as lost; the next connect logs its end
  std::int64_t outage_since_ns_ = 0;
  std::uint64_t dropped_at_outage_ = 0;
  int goodbye_mid_ = -1;
  bool goodbye_sent_ = false;
  std::thread retry_thread_;  // only while the first connect has not started
};

}  // namespace graspd::mqtt
