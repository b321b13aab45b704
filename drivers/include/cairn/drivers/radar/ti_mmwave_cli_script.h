#pragma once
// The TI mmWave out-of-box demo CLI configuration script (protocols.md §5.3): ASCII commands, one per
// line, '%' comment lines. Parsing checks every command name against the §5.3 table and the argument
// count where the table fixes it; the structured TiMmwaveRadarConfig covers the chirp/frame
// commands cairn sets (channelCfg, profileCfg, chirpCfg, frameCfg, guiMonitor) and renders the full
// typical IWR1843/IWR6843 sequence of §5.3 with them. Derived FMCW parameters follow §5.3/§5.5.
//
// Parsing is configuration: it returns Result with "line N: …" messages, never throws.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "cairn/core/result.h"

namespace cairn::drivers {

struct TiMmwaveCliCommand {
  std::string name;                    // e.g. "profileCfg"
  std::vector<std::string> arguments;  // as written (numbers stay text: the device parses them)

  std::string to_line() const;  // "name arg1 arg2" without the newline
  bool operator==(const TiMmwaveCliCommand&) const = default;
};

// Parses a .cfg script: blank lines and lines starting with '%' are skipped, '\r' is ignored, fields
// are separated by spaces/tabs. Unknown command names and wrong argument counts are errors.
Result<std::vector<TiMmwaveCliCommand>> parse_ti_mmwave_cli_script(std::string_view text);

// Renders commands one per line, each terminated by '\n'.
std::string render_ti_mmwave_cli_script(const std::vector<TiMmwaveCliCommand>& commands);

struct TiMmwaveProfileCfg {
  int profile_id = 0;
  double start_frequency_ghz = 77.0;
  double idle_time_us = 267.0;
  double adc_start_time_us = 7.0;
  double ramp_end_time_us = 57.14;
  int tx_out_power = 0;
  int tx_phase_shifter = 0;
  double frequency_slope_mhz_per_us = 70.0;
  double tx_start_time_us = 1.0;
  int num_adc_samples = 256;
  int dig_out_sample_rate_ksps = 5209;
  int hpf_corner_freq1 = 0;
  int hpf_corner_freq2 = 0;
  int rx_gain_db = 30;
};

struct TiMmwaveChirpCfg {
  int start_index = 0;
  int end_index = 0;
  int profile_id = 0;
  double start_freq_var = 0, freq_slope_var = 0, idle_time_var = 0, adc_start_time_var = 0;
  int tx_enable_mask = 1;
};

struct TiMmwaveFrameCfg {
  int chirp_start_index = 0;
  int chirp_end_index = 2;
  int num_loops = 16;
  int num_frames = 0;  // 0 = infinite
  double frame_periodicity_ms = 100.0;
  int trigger_select = 1;  // 1 = software
  double frame_trigger_delay_ms = 0.0;
};

struct TiMmwaveGuiMonitor {
  int detected_objects = 1;  // 1 = points + side info
  int log_mag_range = 1;
  int noise_profile = 0;
  int range_azimuth_heat_map = 0;
  int range_doppler_heat_map = 0;
  int stats_info = 1;
};

// The chirp/frame part of the configuration; the defaults are the §5.3 typical IWR1843 sequence.
struct TiMmwaveRadarConfig {
  int rx_channel_mask = 15;
  int tx_channel_mask = 7;
  TiMmwaveProfileCfg profile;
  std::vector<TiMmwaveChirpCfg> chirps = {{0, 0, 0, 0, 0, 0, 0, 1}, {1, 1, 0, 0, 0, 0, 0, 4}, {2, 2, 0, 0, 0, 0, 0, 2}};
  TiMmwaveFrameCfg frame;
  TiMmwaveGuiMonitor gui_monitor;
};

// The full §5.3 sequence (sensorStop, flushCfg, …, sensorStart) with `config`'s values filled in.
std::vector<TiMmwaveCliCommand> make_ti_mmwave_cli_script(const TiMmwaveRadarConfig& config);

// Extracts channelCfg/profileCfg/chirpCfg/frameCfg/guiMonitor from parsed commands (others are
// ignored). Errors on unparsable numbers, a missing profileCfg/frameCfg, or several profiles.
Result<TiMmwaveRadarConfig> ti_mmwave_config_from_commands(const std::vector<TiMmwaveCliCommand>& commands);

struct TiMmwaveDerivedParameters {
  int num_tx = 0;                         // chirps per loop (TDM)
  double range_resolution_m = 0;          // c / (2 B), B = S N / Fs
  double max_range_m = 0;                 // Fs c / (2 S), complex sampling
  double chirp_period_us = 0;             // idle + ramp end
  double loop_period_us = 0;              // Tc = num_tx × chirp period
  double max_velocity_m_s = 0;            // λ / (4 Tc), λ at the start frequency
  double velocity_resolution_m_s = 0;     // λ / (2 M Tc), M = numLoops
  double frame_rate_hz = 0;               // 1 / framePeriodicity
};
TiMmwaveDerivedParameters derive_ti_mmwave_parameters(const TiMmwaveRadarConfig& config);

}  // namespace cairn::drivers
