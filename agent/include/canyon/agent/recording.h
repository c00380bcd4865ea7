// What an agent replays: one receiver's observation epochs and its navigation data, turned into
// the DDS messages it publishes (rt/canyon/raw and rt/canyon/nav, docs/dds.md). Where the
// observations come from (a scenario's simulated receiver, a RINEX recording) is the caller's
// business (tools/: agent/ links no scenario code, DESIGN.md); docs/live.md, "Agents".
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "canyon/dds/convert.h"
#include "canyon/gnss/diagnostic.h"
#include "canyon/gnss/ephemeris.h"
#include "canyon/gnss/observation.h"
#include "canyon/msg/NavData.h"
#include "canyon/msg/RawEpoch.h"

namespace canyon::agent {

// One receiver's observations and the navigation data that goes with them.
struct ReceiverRecording {
  std::string name;            // where it came from, for messages ("rover.obs", "RX5 of x.yaml")
  std::string receiver_model;  // sent in every raw epoch ("ublox-m8t"); <= 64 characters
  gnss::ObsData obs;           // epochs in time order; event records (flags 2-5) are skipped
  gnss::NavData nav;
};

// The messages of one agent, ready to go: the raw epochs in order (sequence numbers 0, 1, ...)
// and the navigation data.
struct AgentMessages {
  std::vector<msg::RawEpoch> epochs;
  std::vector<gnss::GpsTime> times;  // epochs[k]'s time tag
  msg::NavData nav;
  std::size_t nav_ephemerides = 0;  // Kepler + GLONASS sets in `nav`
  // How nav was made: "whole" or "window of +-N s around the epochs" (the whole set did not fit
  // the message's capacities, convert.h).
  std::string nav_note;
  std::size_t skipped_events = 0;  // event records of the recording (no measurements)
};

// The observation epochs (flags 0 and 1, with a time tag) of `recording`, at most max_epochs
// of them (0: all), each as a RawEpoch of `agent_id` made by dds::ToRawEpochMessage from the
// RINEX epoch (so that the server's dds::CodeMeasurementsFromMessage gives what
// gnss::ExtractCodeMeasurements gives `canyon run`), and the navigation data as one message of
// source `agent_id`: the whole set when it fits, else the ephemerides whose toe lies within a
// window around the epochs (dds::NavDataWindow; 4 h, then 2 h, 1 h beyond the span).
// Errors, located in recording.name (the epoch's source line when known): an invalid agent id,
// an epoch that does not fit a message, time tags that do not increase, no observation epoch,
// navigation data that does not fit even in the smallest window.
gnss::Parsed<AgentMessages> BuildAgentMessages(const std::string& agent_id,
                                               const ReceiverRecording& recording,
                                               std::size_t max_epochs = 0);

}  // namespace canyon::agent
