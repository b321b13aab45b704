#include "cairn/drivers/radar/ti_mmwave_cli_script.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdlib>

#include <fmt/format.h>

namespace cairn::drivers {

namespace {

struct CommandSpec {
  std::string_view name;
  std::size_t min_args;
  std::size_t max_args;
};

// protocols.md §5.3 table; argument counts from its parameter lists and typical sequence.
constexpr std::size_t kAny = 1000;
constexpr CommandSpec kCommands[] = {
    {"sensorStop", 0, 0},
    {"flushCfg", 0, 0},
    {"dfeDataOutputMode", 1, 1},
    {"channelCfg", 3, 3},
    {"adcCfg", 2, 2},
    {"adcbufCfg", 5, 5},
    {"profileCfg", 14, 14},
    {"chirpCfg", 8, 8},
    {"frameCfg", 7, 7},
    {"lowPower", 2, 2},
    {"guiMonitor", 7, 7},
    {"cfarCfg", 9, 9},
    {"multiObjBeamForming", 3, 3},
    {"clutterRemoval", 2, 2},
    {"calibDcRangeSig", 5, 5},
    {"extendedMaxVelocity", 2, 2},
    {"lvdsStreamCfg", 4, 4},
    {"compRangeBiasAndRxChanPhase", 3, kAny},  // rangeBias + Re/Im per virtual channel
    {"measureRangeBiasAndRxChanPhase", 3, 3},
    {"CQRxSatMonitor", 5, 5},
    {"CQSigImgMonitor", 3, 3},
    {"analogMonitor", 2, 2},
    {"aoaFovCfg", 5, 5},
    {"cfarFovCfg", 4, 4},
    {"calibData", 3, 3},
    {"configDataPort", 2, 2},
    {"queryDemoStatus", 0, 0},
    {"version", 0, 0},
    {"sensorStart", 0, 1},
};

const CommandSpec* find_spec(std::string_view name) {
  for (const CommandSpec& s : kCommands) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

std::vector<std::string> split_fields(std::string_view line) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > b) out.emplace_back(line.substr(b, i - b));
  }
  return out;
}

// Numbers are rendered the shortest way that round-trips (57.14, not 57.140000).
std::string num(double v) { return fmt::format("{}", v); }
std::string num(int v) { return std::to_string(v); }

bool parse_double(const std::string& s, double& out) {
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, out);
  return r.ec == std::errc() && r.ptr == end && std::isfinite(out);
}
bool parse_int(const std::string& s, int& out) {
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, out);
  return r.ec == std::errc() && r.ptr == end;
}

TiMmwaveCliCommand cmd(std::string name, std::vector<std::string> args = {}) { return {std::move(name), std::move(args)}; }

}  // namespace

std::string TiMmwaveCliCommand::to_line() const {
  std::string line = name;
  for (const std::string& a : arguments) {
    line += ' ';
    line += a;
  }
  return line;
}

Result<std::vector<TiMmwaveCliCommand>> parse_ti_mmwave_cli_script(std::string_view text) {
  std::vector<TiMmwaveCliCommand> out;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    std::string_view line = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    auto fields = split_fields(line);
    if (fields.empty() || fields[0].front() == '%') continue;
    const CommandSpec* spec = find_spec(fields[0]);
    if (spec == nullptr) return Error{fmt::format("line {}: unknown TI mmWave CLI command '{}'", line_no, fields[0])};
    const std::size_t nargs = fields.size() - 1;
    if (nargs < spec->min_args || nargs > spec->max_args) {
      return Error{spec->min_args == spec->max_args
                       ? fmt::format("line {}: {} takes {} arguments, got {}", line_no, fields[0], spec->min_args, nargs)
                       : fmt::format("line {}: {} takes {}..{} arguments, got {}", line_no, fields[0], spec->min_args,
                                     spec->max_args == kAny ? std::string("n") : std::to_string(spec->max_args), nargs)};
    }
    TiMmwaveCliCommand c;
    c.name = std::move(fields[0]);
    c.arguments.assign(std::make_move_iterator(fields.begin() + 1), std::make_move_iterator(fields.end()));
    out.push_back(std::move(c));
  }
  return out;
}

std::string render_ti_mmwave_cli_script(const std::vector<TiMmwaveCliCommand>& commands) {
  std::string out;
  for (const TiMmwaveCliCommand& c : commands) {
    out += c.to_line();
    out += '\n';
  }
  return out;
}

std::vector<TiMmwaveCliCommand> make_ti_mmwave_cli_script(const TiMmwaveRadarConfig& c) {
  const TiMmwaveProfileCfg& p = c.profile;
  const TiMmwaveFrameCfg& f = c.frame;
  const TiMmwaveGuiMonitor& g = c.gui_monitor;
  std::vector<TiMmwaveCliCommand> s;
  s.push_back(cmd("sensorStop"));
  s.push_back(cmd("flushCfg"));
  s.push_back(cmd("dfeDataOutputMode", {"1"}));
  s.push_back(cmd("channelCfg", {num(c.rx_channel_mask), num(c.tx_channel_mask), "0"}));
  s.push_back(cmd("adcCfg", {"2", "1"}));
  s.push_back(cmd("adcbufCfg", {"-1", "0", "1", "1", "1"}));
  s.push_back(cmd("profileCfg", {num(p.profile_id), num(p.start_frequency_ghz), num(p.idle_time_us), num(p.adc_start_time_us),
                                 num(p.ramp_end_time_us), num(p.tx_out_power), num(p.tx_phase_shifter),
                                 num(p.frequency_slope_mhz_per_us), num(p.tx_start_time_us), num(p.num_adc_samples),
                                 num(p.dig_out_sample_rate_ksps), num(p.hpf_corner_freq1), num(p.hpf_corner_freq2),
                                 num(p.rx_gain_db)}));
  for (const TiMmwaveChirpCfg& ch : c.chirps) {
    s.push_back(cmd("chirpCfg", {num(ch.start_index), num(ch.end_index), num(ch.profile_id), num(ch.start_freq_var),
                                 num(ch.freq_slope_var), num(ch.idle_time_var), num(ch.adc_start_time_var),
                                 num(ch.tx_enable_mask)}));
  }
  s.push_back(cmd("frameCfg", {num(f.chirp_start_index), num(f.chirp_end_index), num(f.num_loops), num(f.num_frames),
                               num(f.frame_periodicity_ms), num(f.trigger_select), num(f.frame_trigger_delay_ms)}));
  s.push_back(cmd("lowPower", {"0", "0"}));
  s.push_back(cmd("guiMonitor", {"-1", num(g.detected_objects), num(g.log_mag_range), num(g.noise_profile),
                                 num(g.range_azimuth_heat_map), num(g.range_doppler_heat_map), num(g.stats_info)}));
  s.push_back(cmd("cfarCfg", {"-1", "0", "2", "8", "4", "3", "0", "15", "1"}));
  s.push_back(cmd("cfarCfg", {"-1", "1", "0", "4", "2", "3", "1", "15", "1"}));
  s.push_back(cmd("multiObjBeamForming", {"-1", "1", "0.5"}));
  s.push_back(cmd("clutterRemoval", {"-1", "0"}));
  s.push_back(cmd("calibDcRangeSig", {"-1", "0", "-5", "8", "256"}));
  s.push_back(cmd("extendedMaxVelocity", {"-1", "0"}));
  s.push_back(cmd("lvdsStreamCfg", {"-1", "0", "0", "0"}));
  // Unit phase compensation for every TX×RX virtual channel (Re 1, Im 0).
  std::vector<std::string> comp = {"0.0"};
  const int virtual_channels = std::popcount(static_cast<unsigned>(c.rx_channel_mask)) *
                               std::popcount(static_cast<unsigned>(c.tx_channel_mask));
  for (int i = 0; i < virtual_channels; ++i) {
    comp.emplace_back("1");
    comp.emplace_back("0");
  }
  s.push_back(cmd("compRangeBiasAndRxChanPhase", std::move(comp)));
  s.push_back(cmd("measureRangeBiasAndRxChanPhase", {"0", "1.5", "0.2"}));
  s.push_back(cmd("CQRxSatMonitor", {"0", "3", "5", "121", "0"}));
  s.push_back(cmd("CQSigImgMonitor", {"0", "127", "4"}));
  s.push_back(cmd("analogMonitor", {"0", "0"}));
  s.push_back(cmd("aoaFovCfg", {"-1", "-90", "90", "-90", "90"}));
  s.push_back(cmd("cfarFovCfg", {"-1", "0", "0", "8.92"}));
  s.push_back(cmd("cfarFovCfg", {"-1", "1", "-1", "1.00"}));
  s.push_back(cmd("calibData", {"0", "0", "0"}));
  s.push_back(cmd("sensorStart"));
  return s;
}

Result<TiMmwaveRadarConfig> ti_mmwave_config_from_commands(const std::vector<TiMmwaveCliCommand>& commands) {
  TiMmwaveRadarConfig c;
  c.chirps.clear();
  bool have_profile = false, have_frame = false;
  for (std::size_t k = 0; k < commands.size(); ++k) {
    const TiMmwaveCliCommand& cm = commands[k];
    const auto& a = cm.arguments;
    bool ok = true;
    auto I = [&](std::size_t i, int& v) { ok = ok && i < a.size() && parse_int(a[i], v); };
    auto D = [&](std::size_t i, double& v) { ok = ok && i < a.size() && parse_double(a[i], v); };
    if (cm.name == "channelCfg") {
      I(0, c.rx_channel_mask);
      I(1, c.tx_channel_mask);
    } else if (cm.name == "profileCfg") {
      if (have_profile) return Error{fmt::format("command {}: only one profileCfg is supported", k + 1)};
      have_profile = true;
      TiMmwaveProfileCfg& p = c.profile;
      I(0, p.profile_id); D(1, p.start_frequency_ghz); D(2, p.idle_time_us); D(3, p.adc_start_time_us);
      D(4, p.ramp_end_time_us); I(5, p.tx_out_power); I(6, p.tx_phase_shifter); D(7, p.frequency_slope_mhz_per_us);
      D(8, p.tx_start_time_us); I(9, p.num_adc_samples); I(10, p.dig_out_sample_rate_ksps); I(11, p.hpf_corner_freq1);
      I(12, p.hpf_corner_freq2); I(13, p.rx_gain_db);
    } else if (cm.name == "chirpCfg") {
      TiMmwaveChirpCfg ch;
      I(0, ch.start_index); I(1, ch.end_index); I(2, ch.profile_id); D(3, ch.start_freq_var); D(4, ch.freq_slope_var);
      D(5, ch.idle_time_var); D(6, ch.adc_start_time_var); I(7, ch.tx_enable_mask);
      c.chirps.push_back(ch);
    } else if (cm.name == "frameCfg") {
      have_frame = true;
      TiMmwaveFrameCfg& f = c.frame;
      I(0, f.chirp_start_index); I(1, f.chirp_end_index); I(2, f.num_loops); I(3, f.num_frames);
      D(4, f.frame_periodicity_ms); I(5, f.trigger_select); D(6, f.frame_trigger_delay_ms);
    } else if (cm.name == "guiMonitor") {
      TiMmwaveGuiMonitor& g = c.gui_monitor;
      I(1, g.detected_objects); I(2, g.log_mag_range); I(3, g.noise_profile); I(4, g.range_azimuth_heat_map);
      I(5, g.range_doppler_heat_map); I(6, g.stats_info);
    }
    if (!ok) return Error{fmt::format("command {} ({}): a parameter is not a number: '{}'", k + 1, cm.name, cm.to_line())};
  }
  if (!have_profile) return Error{"no profileCfg command"};
  if (!have_frame) return Error{"no frameCfg command"};
  return c;
}

TiMmwaveDerivedParameters derive_ti_mmwave_parameters(const TiMmwaveRadarConfig& c) {
  constexpr double kC = 299792458.0;
  const TiMmwaveProfileCfg& p = c.profile;
  TiMmwaveDerivedParameters d;
  d.num_tx = std::max(1, c.frame.chirp_end_index - c.frame.chirp_start_index + 1);
  const double slope_hz_s = p.frequency_slope_mhz_per_us * 1e12;
  const double fs_hz = p.dig_out_sample_rate_ksps * 1e3;
  const double bandwidth_hz = slope_hz_s * p.num_adc_samples / fs_hz;
  d.range_resolution_m = kC / (2.0 * bandwidth_hz);
  d.max_range_m = fs_hz * kC / (2.0 * slope_hz_s);
  d.chirp_period_us = p.idle_time_us + p.ramp_end_time_us;
  d.loop_period_us = d.num_tx * d.chirp_period_us;
  const double lambda_m = kC / (p.start_frequency_ghz * 1e9);
  const double tc_s = d.loop_period_us * 1e-6;
  d.max_velocity_m_s = lambda_m / (4.0 * tc_s);
  d.velocity_resolution_m_s = lambda_m / (2.0 * c.frame.num_loops * tc_s);
  d.frame_rate_hz = c.frame.frame_periodicity_ms > 0 ? 1000.0 / c.frame.frame_periodicity_ms : 0.0;
  return d;
}

}  // namespace cairn::drivers
