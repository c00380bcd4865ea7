#include "canyon/agent/recording.h"

#include <algorithm>
#include <string>

#include "canyon/dds/validate.h"

namespace canyon::agent {

namespace {

// Beyond the epochs' span, the windows tried in turn when the whole navigation data does not fit
// one message: a GPS ephemeris serves up to 2 h from its toe (IS-GPS-200's 4 h curve-fit
// interval), a GLONASS one some 15 min from its tb (a new set every 30 min), so 4 h keeps every
// set a receiver could pick; the smaller windows are for files of many days.
constexpr double kWindowMargins_s[] = {4 * 3600.0, 2 * 3600.0, 3600.0};

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", s);
  return buf;
}

}  // namespace

gnss::Parsed<AgentMessages> BuildAgentMessages(const std::string& agent_id,
                                               const ReceiverRecording& recording,
                                               std::size_t max_epochs) {
  gnss::Parsed<AgentMessages> out;
  gnss::DiagnosticSink errors(recording.name);
  if (const std::string bad = dds::ValidateId(agent_id, "agent id"); !bad.empty()) {
    errors.Add(0, "agent id", bad);
    out.errors = errors.Take();
    return out;
  }
  AgentMessages& m = out.value;
  dds::RawEpochHeader header;
  header.agent_id = agent_id;
  header.receiver_model = recording.receiver_model;
  for (const gnss::ObsEpoch& epoch : recording.obs.epochs) {
    if (!epoch.has_time || !epoch.IsObservation()) {
      ++m.skipped_events;
      continue;
    }
    if (max_epochs > 0 && m.epochs.size() == max_epochs) break;
    if (!m.times.empty() && !(epoch.time > m.times.back())) {
      errors.Add(
          epoch.source_line,
          "epoch time",
          "time tags must increase: " + gnss::FormatCivil(gnss::CivilFromGpsTime(epoch.time), 3) +
              " GPST after " + gnss::FormatCivil(gnss::CivilFromGpsTime(m.times.back()), 3));
      continue;
    }
    header.sequence_number = m.epochs.size();
    dds::Result<msg::RawEpoch> message =
        dds::ToRawEpochMessage(header, recording.obs.header, epoch);
    if (!message.ok()) {
      errors.Add(epoch.source_line, "epoch", message.error);
      continue;
    }
    m.epochs.push_back(std::move(message.value));
    m.times.push_back(epoch.time);
  }
  if (m.epochs.empty() && errors.empty()) {
    errors.Add(0, "epochs", "no observation epoch to publish");
  }

  // The navigation data: whole if it fits, else a window around the epochs.
  dds::Result<msg::NavData> nav = dds::ToNavMessage(agent_id, recording.nav);
  m.nav_ephemerides = recording.nav.NumEphemerides();
  m.nav_note = "whole";
  if (!nav.ok() && !m.times.empty()) {
    const gnss::GpsTime mid = m.times.front() + 0.5 * (m.times.back() - m.times.front());
    const double half_span_s = 0.5 * (m.times.back() - m.times.front());
    for (const double margin_s : kWindowMargins_s) {
      const gnss::NavData window = dds::NavDataWindow(recording.nav, mid, half_span_s + margin_s);
      dds::Result<msg::NavData> w = dds::ToNavMessage(agent_id, window);
      if (w.ok()) {
        nav = std::move(w);
        m.nav_ephemerides = window.NumEphemerides();
        m.nav_note = "window of +-" + Seconds(half_span_s + margin_s) + " s around the epochs";
        break;
      }
    }
  }
  if (!nav.ok()) {
    errors.Add(0, "navigation data", nav.error);
  } else {
    m.nav = std::move(nav.value);
  }
  out.errors = errors.Take();
  return out;
}

}  // namespace canyon::agent
