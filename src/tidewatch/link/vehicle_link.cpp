#include "tidewatch/link/vehicle_link.hpp"

#include <cmath>
#include <stdexcept>

namespace tidewatch::link {

namespace {

std::uint8_t checked_id(int v, int lo, const char* what) {
  if (v < lo || v > 255) {
    throw std::invalid_argument(std::string("vehicle link: ") + what + " = " + std::to_string(v) + "; expected " +
                                std::to_string(lo) + "..255");
  }
  return static_cast<std::uint8_t>(v);
}

}  // namespace

void VehicleLinkOptions::describe(ParamList& list) {
  list.add("system_id", &system_id, 1, 255, "1", "our MAVLink system id (ground station; ArduSub SYSID_MYGCS)");
  list.add("component_id", &component_id, 1, 255, "1", "our component id (190 = MAV_COMP_ID_MISSIONPLANNER)");
  list.add("target_system", &target_system, 0, 255, "1", "the vehicle's system id (ArduSub SYSID_THISMAV)");
  list.add("target_component", &target_component, 0, 255, "1", "the vehicle's autopilot component id");
  list.add("heartbeat_period_s", &heartbeat_period_s, 0.05, 10.0, "s", "HEARTBEAT interval (1 Hz)");
  list.add("rc_override", &rc_override, "also send RC_CHANNELS_OVERRIDE (1100-1900 us) with each MANUAL_CONTROL");
  list.add("final_neutral_copies", &final_neutral_copies, 1, 10, "1",
           "copies of the final neutral command when the link stops (one may be lost over UDP)");
}

ArduSubMapping VehicleLinkOptions::mapping() const {
  ArduSubMapping m;
  m.target_system = checked_id(target_system, 0, "target_system");
  m.target_component = checked_id(target_component, 0, "target_component");
  return m;
}

UdpTransport::UdpTransport(const UdpEndpoint& remote) : socket_(SocketAddress{}), remote_(resolve(remote)) {}

SendStatus UdpTransport::send(const std::vector<std::uint8_t>& datagram) { return socket_.send_to(datagram, remote_); }

std::optional<std::vector<std::uint8_t>> UdpTransport::try_receive() {
  auto d = socket_.receive(0.0);
  if (!d) return std::nullopt;
  return std::move(d->bytes);
}

const char* to_string(CommandTrust trust) {
  switch (trust) {
    case CommandTrust::kTrusted: return "trusted";
    case CommandTrust::kNoFrame: return "no_frame";
    case CommandTrust::kPipelineFailure: return "pipeline_failure";
    case CommandTrust::kNoEscape: return "no_escape";
  }
  return "no_frame";
}

VehicleLink::VehicleLink(const VehicleLinkOptions& options, std::unique_ptr<DatagramTransport> transport)
    : options_(options),
      transport_(std::move(transport)),
      encoder_(checked_id(options.system_id, 1, "system_id"), checked_id(options.component_id, 1, "component_id")) {
  options_.mapping();  // validates the target ids
  if (!(options_.heartbeat_period_s > 0.0) || !std::isfinite(options_.heartbeat_period_s)) {
    throw std::invalid_argument("vehicle link: heartbeat_period_s = " + std::to_string(options_.heartbeat_period_s) +
                                "; expected a positive number of seconds");
  }
  if (!transport_) throw std::invalid_argument("vehicle link: no transport");
  if (options_.final_neutral_copies < 1 || options_.final_neutral_copies > 10) {
    throw std::invalid_argument("vehicle link: final_neutral_copies = " + std::to_string(options_.final_neutral_copies) +
                                "; expected 1..10");
  }
}

VehicleLink VehicleLink::open_udp(const std::string& endpoint, const VehicleLinkOptions& options) {
  return VehicleLink(options, std::make_unique<UdpTransport>(UdpEndpoint::parse(endpoint)));
}

SendStatus VehicleLink::send(const std::vector<std::uint8_t>& datagram) {
  const SendStatus s = transport_->send(datagram);
  if (s == SendStatus::kWouldBlock) ++stats_.dropped_would_block;
  if (s == SendStatus::kError) ++stats_.send_errors;
  return s;
}

void VehicleLink::tick(double now_s) {
  if (stopped_) return;
  // Due after a full period; also when the caller's clock went backwards (a restarted clock).
  const bool due = !last_heartbeat_s_ || now_s - *last_heartbeat_s_ >= options_.heartbeat_period_s ||
                   now_s < *last_heartbeat_s_ || !std::isfinite(now_s);
  if (!due) return;
  Heartbeat hb;  // MAV_TYPE_GCS, MAV_AUTOPILOT_INVALID, MAV_STATE_ACTIVE
  send(encoder_.encode(hb));
  ++stats_.heartbeats_sent;
  last_heartbeat_s_ = now_s;
}

LinkCommand VehicleLink::send_setpoints(double now_s, const Setpoints& u, CommandTrust trust) {
  if (stopped_) {
    ++stats_.commands_after_stop;
    LinkCommand none;
    none.sent = false;
    none.status = SendStatus::kError;
    return none;
  }
  tick(now_s);
  const bool finite = std::isfinite(u.surge) && std::isfinite(u.yaw) && std::isfinite(u.heave);
  if (trust == CommandTrust::kTrusted && !finite) trust = CommandTrust::kPipelineFailure;
  const bool neutral = trust != CommandTrust::kTrusted;
  const Setpoints sent = neutral ? Setpoints{} : u;
  const ArduSubMapping mapping = options_.mapping();

  LinkCommand cmd;
  cmd.trust = trust;
  cmd.neutral = neutral;
  cmd.manual_control = manual_control_from_setpoints(sent, mapping);
  cmd.status = send(encoder_.encode(cmd.manual_control));
  ++stats_.manual_control_sent;
  if (neutral) ++stats_.neutral_commands;
  if (options_.rc_override) {
    send(encoder_.encode(rc_override_from_setpoints(sent, mapping)));
    ++stats_.rc_override_sent;
  }
  return cmd;
}

LinkCommand VehicleLink::send_control(double now_s, const ControlOutput& control) {
  const CommandTrust trust =
      control.source == EscapeSource::kNeutral ? CommandTrust::kPipelineFailure : CommandTrust::kTrusted;
  return send_setpoints(now_s, control.setpoints, trust);
}

LinkCommand VehicleLink::send_neutral(double now_s, CommandTrust why) {
  if (why == CommandTrust::kTrusted) why = CommandTrust::kNoFrame;
  return send_setpoints(now_s, Setpoints{}, why);
}

LinkCommand VehicleLink::stop_neutral(double now_s) {
  if (stopped_) return send_neutral(now_s, CommandTrust::kNoFrame);  // counted, not sent
  LinkCommand last;
  for (int i = 0; i < options_.final_neutral_copies; ++i) last = send_neutral(now_s, CommandTrust::kNoFrame);
  stopped_ = true;
  return last;
}

void VehicleLink::poll() {
  // Bounded, so a flooding peer cannot hold the frame loop.
  for (int i = 0; i < 64; ++i) {
    auto datagram = transport_->try_receive();
    if (!datagram) break;
    for (const Frame& f : parser_.push(*datagram)) {
      if (auto hb = decode<Heartbeat>(f)) {
        vehicle_heartbeat_ = *hb;
        ++stats_.vehicle_heartbeats;
      }
    }
  }
}

}  // namespace tidewatch::link
