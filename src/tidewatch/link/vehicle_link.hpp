#pragma once
// The ground-station side of the vehicle link: HEARTBEAT at 1 Hz and MANUAL_CONTROL (optionally
// RC_CHANNELS_OVERRIDE) once per processed frame, over a datagram transport (UDP in practice).
//
// The link owns no thread and no clock: the caller passes its own time to tick() / send_*(), so the
// frame loop is never blocked (sends are non-blocking; a full socket drops and counts) and tests run
// without real time. A command that cannot be trusted is sent as neutral (see CommandTrust).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tidewatch/core/params.hpp"
#include "tidewatch/link/ardusub.hpp"
#include "tidewatch/link/mavlink.hpp"
#include "tidewatch/link/udp.hpp"
#include "tidewatch/core/control_types.hpp"

namespace tidewatch::link {

struct VehicleLinkOptions {
  int system_id = 255;       ///< our MAVLink system id (ground station; ArduSub's SYSID_MYGCS default 255)
  int component_id = kMavCompIdMissionplanner;  ///< our component id (MAV_COMP_ID_MISSIONPLANNER = 190)
  int target_system = 1;     ///< the vehicle's system id (ArduSub SYSID_THISMAV default 1)
  int target_component = 1;  ///< the vehicle's autopilot component (RC_CHANNELS_OVERRIDE)
  double heartbeat_period_s = 1.0;  ///< HEARTBEAT interval
  bool rc_override = false;  ///< also send RC_CHANNELS_OVERRIDE with every MANUAL_CONTROL
  /// Copies of the final neutral command (stop_neutral()): over UDP one may be lost, and the vehicle
  /// would then hold the last command until its failsafe. Duplicates of a state message are harmless.
  int final_neutral_copies = 3;

  void describe(ParamList& list);
  ArduSubMapping mapping() const;
};

/// Where a datagram goes; UDP in practice, a recorder in tests.
class DatagramTransport {
 public:
  virtual ~DatagramTransport() = default;
  virtual SendStatus send(const std::vector<std::uint8_t>& datagram) = 0;
  /// A datagram that already arrived, without waiting; none by default.
  virtual std::optional<std::vector<std::uint8_t>> try_receive() { return std::nullopt; }
};

/// Sends to one fixed UDP address from an ephemeral local port; receives the replies.
class UdpTransport : public DatagramTransport {
 public:
  explicit UdpTransport(const UdpEndpoint& remote);
  SendStatus send(const std::vector<std::uint8_t>& datagram) override;
  std::optional<std::vector<std::uint8_t>> try_receive() override;
  const UdpSocket& socket() const { return socket_; }
  const SocketAddress& remote() const { return remote_; }

 private:
  UdpSocket socket_;
  SocketAddress remote_;
};

/// Why a command is or is not trusted.
enum class CommandTrust {
  kTrusted,          ///< setpoints from a processed frame (a valid RoI, or the paper's upward escape)
  kNoFrame,          ///< no frame arrived in time
  kPipelineFailure,  ///< the frame could not be processed (EscapeSource::kNeutral, non-finite setpoints)
  kNoEscape,         ///< a fallback without an escape direction
};
const char* to_string(CommandTrust trust);

/// What one send_* call put on the link.
struct LinkCommand {
  ManualControl manual_control;
  bool neutral = true;  ///< the command sent is the neutral one
  CommandTrust trust = CommandTrust::kNoFrame;
  SendStatus status = SendStatus::kSent;  ///< of the MANUAL_CONTROL datagram (the last copy for stop_neutral)
  bool sent = true;  ///< false: the link was stopped, nothing was put on it
};

struct VehicleLinkStats {
  std::uint64_t heartbeats_sent = 0;
  std::uint64_t manual_control_sent = 0;
  std::uint64_t rc_override_sent = 0;
  std::uint64_t neutral_commands = 0;   ///< commands replaced by neutral (untrusted)
  std::uint64_t dropped_would_block = 0;
  std::uint64_t send_errors = 0;
  std::uint64_t vehicle_heartbeats = 0;  ///< HEARTBEATs received from the vehicle (poll())
  std::uint64_t commands_after_stop = 0;  ///< send_* calls after stop_neutral(), not sent
};

class VehicleLink {
 public:
  /// Throws std::invalid_argument for ids outside 1..255 (target 0..255) or a non-positive period.
  VehicleLink(const VehicleLinkOptions& options, std::unique_ptr<DatagramTransport> transport);
  /// Convenience: a link over UDP to `endpoint` (`udp:HOST:PORT`); throws LinkError.
  static VehicleLink open_udp(const std::string& endpoint, const VehicleLinkOptions& options = {});

  /// Sends HEARTBEAT when one is due (the first call always sends one).
  void tick(double now_s);
  /// Sends the setpoints as MANUAL_CONTROL (and RC override), or neutral unless `trust` is kTrusted
  /// and every setpoint is finite. Calls tick(now_s) first.
  LinkCommand send_setpoints(double now_s, const Setpoints& u, CommandTrust trust = CommandTrust::kTrusted);
  /// The control step's output: kRoi and kUpwardFallback are trusted, kNeutral is a pipeline failure.
  LinkCommand send_control(double now_s, const ControlOutput& control);
  /// Sends the neutral command.
  LinkCommand send_neutral(double now_s, CommandTrust why);
  /// Ends the link's commanding: HEARTBEAT when due, then the neutral command final_neutral_copies
  /// times, and from then on send_setpoints / send_control / send_neutral / tick put nothing on the
  /// link (they return sent = false), so no command can follow the final neutral one. poll() still
  /// reads. A second call sends nothing. Meant for the end of a run, normal or interrupted: call it
  /// from the frame loop (not from a signal handler) once the loop has stopped.
  LinkCommand stop_neutral(double now_s);
  bool stopped() const { return stopped_; }
  /// Reads datagrams that already arrived (never waits) and counts the vehicle's HEARTBEATs.
  void poll();

  const VehicleLinkStats& stats() const { return stats_; }
  const ParserStats& parser_stats() const { return parser_.stats(); }
  /// The last HEARTBEAT the vehicle sent, if any.
  const std::optional<Heartbeat>& vehicle_heartbeat() const { return vehicle_heartbeat_; }
  const VehicleLinkOptions& options() const { return options_; }

 private:
  SendStatus send(const std::vector<std::uint8_t>& datagram);

  VehicleLinkOptions options_;
  std::unique_ptr<DatagramTransport> transport_;
  FrameEncoder encoder_;
  FrameParser parser_;
  std::optional<double> last_heartbeat_s_;
  std::optional<Heartbeat> vehicle_heartbeat_;
  VehicleLinkStats stats_;
  bool stopped_ = false;
};

}  // namespace tidewatch::link
