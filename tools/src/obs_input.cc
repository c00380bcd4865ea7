#include "obs_input.h"

#include "canyon/gnss/rinex_nav.h"

namespace canyon::tools {

ObservationInput ReadObservationInput(const std::string& obs_path,
                                      const std::vector<std::string>& nav_paths,
                                      bool strict,
                                      const std::optional<gnss::GpsTime>& date) {
  ObservationInput in;
  gnss::ReceiverReadOptions options;
  options.strict = strict;
  options.date = date;
  options.keep_quality = false;
  auto log = gnss::ReadReceiverFile(obs_path, options);
  in.format = log.value.format;
  in.errors = std::move(log.errors);
  in.warnings = std::move(log.warnings);
  in.obs = std::move(log.value.obs);
  in.fixes = std::move(log.value.fixes);
  in.log_ephemerides = log.value.nav.NumEphemerides();
  if (in.format != gnss::ReceiverFormat::kRinex) in.log_summary = log.value.stats.Summary();
  if (!nav_paths.empty()) {
    gnss::RinexNavReadOptions nav_options;
    nav_options.strict = strict;
    auto nav = gnss::ReadRinexNavFiles(nav_paths, nav_options);
    in.errors.insert(in.errors.end(), nav.errors.begin(), nav.errors.end());
    in.warnings.insert(in.warnings.end(), nav.warnings.begin(), nav.warnings.end());
    in.nav = std::move(nav.value);
  }
  if (nav_paths.empty()) {
    in.nav = std::move(log.value.nav);
  } else if (in.log_ephemerides > 0) {
    in.nav.Merge(std::move(log.value.nav));
  }
  return in;
}

std::string ParseDateOption(const std::string& text, std::optional<gnss::GpsTime>& date) {
  if (text.empty()) return "";
  date = gnss::ParseCivilTime(text + " 12:00:00");
  if (!date) return "--date: expected YYYY-MM-DD, got '" + text + "'";
  return "";
}

}  // namespace canyon::tools
