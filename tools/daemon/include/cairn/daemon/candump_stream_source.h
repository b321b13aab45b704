#pragma once
// Live CAN source reading a `candump -L` line stream (can.candump_stream): a FIFO, pty or character
// device at a path — the simulator's tracks pty, or `candump -L can0` piped by a CAN gateway where
// cairnd cannot open SocketCAN itself. Each line becomes one packet slot holding the frame's wire bytes
// (16-byte struct can_frame, or 72-byte struct canfd_frame with can.fd_frames), exactly what the
// SocketCAN source delivers, so CanTrackEncoderStage and the recorder cannot tell the two apart.
//
// Stamp: the host monotonic time right after the read() that completed the line, i.e. this host's
// receive time, as the SocketCAN source's kernel stamp is. The line's own stamp is the writer's wall
// clock (a gateway's, possibly another machine) and is not used.
// Counted in SourceCounters: one packet per frame; lines that give no frame in `malformed` (the first
// of each kind is logged with its line number, then rate-limited); reopen attempts after the writer
// went away (EOF/EIO: the path is reopened every 0.5 s, never spun on) in `reopen_attempts`.
// Frames are never dropped for lack of a slot: the thread waits for one (tracks are never_drop).
//
// Throws std::runtime_error "source '<name>': candump stream <path>: <reason>" when the path cannot
// be opened at start-up (missing, a regular file, ...).

#include <cstdint>
#include <memory>
#include <vector>

#include "cairn/daemon/device_source.h"

namespace cairn::daemon {

std::unique_ptr<DeviceSource> make_candump_stream_source(const SourceOptions& options,
                                                         std::vector<std::uint16_t> stream_ids,
                                                         RawPacketFanout& fanout, SourceCounters& counters,
                                                         int realtime_priority);

}  // namespace cairn::daemon
