// The MQTT publisher: graspd's rig on a broker (docs/mqtt.md). An EventSink of the capture pipeline beside the
// socket server: graspd/<rig>/prediction and fused (QoS 0), session (QoS 1), status (RigStatus, retained, QoS 1)
// and online ("true" at connect, retained; the retained last will "false" when graspd dies without a goodbye).
//
// It never blocks the devices: publish() serialises the event and hands it to a bounded queue (drop-oldest,
// counted); a thread of its own feeds the broker connection, whose network I/O is libmosquitto's own thread
// (mosquitto_loop_start). Device status does not queue: each device's latest is kept and the rig's status is
// republished once the thread is free, so a full queue cannot lose it. While the broker is down or away the
// queue holds the newest events (dropping the oldest); libmosquitto reconnects with backoff (1 s, then every
// 2 s) and each outage is logged once, at its start and at its end.
#pragma once

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "capture/interfaces.hpp"
#include "core/result.hpp"
#include "graspd/v1/mqtt.pb.h"
#include "mqtt/config.hpp"
#include "mqtt/drop_queue.hpp"

struct mosquitto;

namespace graspd::mqtt {

struct PublisherInfo {
  std::string server_name;                // RigStatus.server_name
  std::vector<std::string> device_names;  // RigStatus.devices' order (others follow as they appear)
};

class Publisher final : public capture::EventSink {
 public:
  // Starts the connection (a broker that is not there yet is retried, not an error); an error for a
  // configuration libmosquitto refuses (TLS files, client id), naming the key.
  static core::Result<std::unique_ptr<Publisher>> start(const MqttConfig& config, PublisherInfo info);
  // Publishes online = false (retained), waits up to 1 s for it to leave, disconnects.
  ~Publisher() override;
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  // EventSink (any thread; never blocks on the broker).
  void publish(const graspd::v1::Prediction& prediction) override;
  void publish(const graspd::v1::FusedFrame& frame) override;
  void publish(const graspd::v1::DeviceStatus& status) override;
  void publish(const graspd::v1::SessionEvent& event) override;

  graspd::v1::MqttCounters counters() const;
  bool connected() const { return connected_.load(); }

 private:
  struct Event {
    const std::string* topic;  // one of the topic_ strings
    int qos;
    std::string payload;
  };
  Publisher(const MqttConfig& config, PublisherInfo info);
  core::Status begin_connect();
  void run();
  void send(const Event& e);
  void send_status();
  std::string where() const;  // "host:port"
  static void on_connect(mosquitto* m, void* self, int rc);
  static void on_disconnect(mosquitto* m, void* self, int rc);
  static void on_publish(mosquitto* m, void* self, int mid);

  const MqttConfig config_;
  const PublisherInfo info_;
  const std::string prediction_topic_, fused_topic_, status_topic_, session_topic_, online_topic_;
  mosquitto* mosq_ = nullptr;
  DropQueue<Event> queue_;

  bool network_started_ = false;  // libmosquitto's thread runs (set by start(), then only by run())
  std::atomic<bool> connected_{false};
  std::atomic<bool> stop_{false};
  std::atomic<bool> status_dirty_{false};
  std::atomic<std::uint64_t> published_{0}, unsent_{0};
  std::atomic<std::uint32_t> connects_{0};

  mutable std::mutex mutex_;  // the device table, the outage log state, the goodbye's mid
  std::condition_variable changed_;
  std::vector<graspd::v1::DeviceStatus> devices_;
  bool outage_ = false;             // logged as lost; the next connect logs its end
  std::int64_t outage_since_ns_ = 0;
  std::uint64_t dropped_at_outage_ = 0;
  int goodbye_mid_ = -1;
  bool goodbye_sent_ = false;

  std::thread thread_;
};

}  // namespace graspd::mqtt
