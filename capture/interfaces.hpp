// The capture pipeline's two seams towards a front end: EventSink, where the pipeline publishes what clients
// subscribe to (graspd's socket server implements it), and ControlHandler, which answers control requests (the
// pipeline and the recording host implement it; graspd's server and graspctl's session prompt call it).
#pragma once

#include "graspd/v1/graspd.pb.h"

namespace graspd::capture {

// Publishing is thread-safe and never blocks on clients: each call serialises the event once and hands it to
// the server's thread, which queues it for every subscriber of its stream under that subscriber's policy.
class EventSink {
 public:
  virtual ~EventSink() = default;
  virtual void publish(const graspd::v1::Prediction& prediction) = 0;
  virtual void publish(const graspd::v1::FusedFrame& frame) = 0;
  virtual void publish(const graspd::v1::DeviceStatus& status) = 0;  // also updates the device table in Hello
  virtual void publish(const graspd::v1::SessionEvent& event) = 0;
};

// Called on the server's thread for every control request of a client allowed to control (Unix socket, or TCP
// after Authenticate with the token): set_object, load_tree, the session requests. It must not block: a long
// job (loading a tree) starts and its outcome follows as events. Fill `reply` with ok or an Error, and
// reply.session for the session requests.
class ControlHandler {
 public:
  virtual ~ControlHandler() = default;
  virtual void handle(const graspd::v1::ClientMessage& request, graspd::v1::Reply& reply) = 0;
  // Adds the pipeline's part of GetStatus: tree_version, object_name, session, pipeline_running.
  virtual void fill_status(graspd::v1::ServerStatus& status) = 0;
};

}  // namespace graspd::capture
