// What the DDS tests share: a domain id of their own, and synthetic messages.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <string>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include "canyon/dds/convert.h"
#include "canyon/gnss/ephemeris.h"
#include "canyon/gnss/time.h"

namespace canyon::dds::testing {

// What a sample becomes after the writer's serialization and the reader's deserialization
// (PubSub: the generated msg::<Type>PubSubType).
template <typename PubSub, typename Msg>
Msg ThroughCdr(const Msg& in) {
  PubSub type;
  ::eprosima::fastrtps::rtps::SerializedPayload_t payload(
      type.getSerializedSizeProvider(const_cast<Msg*>(&in))());
  EXPECT_TRUE(type.serialize(const_cast<Msg*>(&in), &payload));
  Msg out;
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return out;
}

// A DDS domain id in [100, 200] that no other test process of this host holds: tried from
// 100 + pid % 101 on, each held by an flock on /tmp/canyon-dds-test-domain-<id>.lock for the
// life of the process (parallel ctest runs, and other build trees, then never share a domain
// and never see each other's samples).
inline int TestDomainId() {
  static const int id = [] {
    const int start = static_cast<int>(getpid() % 101);
    for (int i = 0; i < 101; ++i) {
      const int domain = 100 + (start + i) % 101;
      const std::string path = "/tmp/canyon-dds-test-domain-" + std::to_string(domain) + ".lock";
      const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
      if (fd < 0) continue;
      if (flock(fd, LOCK_EX | LOCK_NB) == 0) return domain;  // fd stays open: the lock is held
      close(fd);
    }
    ADD_FAILURE() << "every test domain 100..200 is held by another process";
    return 200;
  }();
  return id;
}

// GPST 2020-06-03 03:00:00 (the HK TST data's hour), week 2108.
inline gnss::GpsTime TestEpochTime() {
  return gnss::GpsTime::FromWeekTowNs(2108, (3 * 86400LL + 3 * 3600LL) * gnss::kNsPerSecond);
}

// A raw epoch of `num_sats` satellites (GPS 1-32, then Galileo 1-36, then BeiDou 1-63), one
// L1/E1/B1I signal each, with every field set to a value that is not round in binary.
inline msg::RawEpoch SyntheticRawEpoch(const std::string& agent_id,
                                       int num_sats,
                                       std::uint64_t sequence_number = 7) {
  msg::RawEpoch m;
  m.agent_id(agent_id);
  m.sequence_number(sequence_number);
  m.rx_time(ToMessage(TestEpochTime().PlusNs(123456789)));
  m.receiver_model("u-blox M8T");
  m.has_rx_clock_offset(true);
  m.rx_clock_offset_s(1.234567890123e-4);
  for (int i = 0; i < num_sats; ++i) {
    msg::RawMeasurement r;
    gnss::SatId sat;
    char band = '1', attribute = 'C';
    if (i < 32) {
      sat = {gnss::Constellation::kGps, i + 1};
    } else if (i < 32 + 36) {
      sat = {gnss::Constellation::kGalileo, i - 32 + 1};
    } else {
      sat = {gnss::Constellation::kBeidou, (i - 68) % 63 + 1};
      band = '2';
      attribute = 'I';
    }
    r.sat(ToMessage(sat));
    r.signal_band(band);
    r.signal_attribute(attribute);
    r.pseudorange_m(2.0e7 + 104729.0 * i + 0.1234567891011 * (i + 1));
    r.has_carrier_phase(true);
    r.carrier_phase_cycles(1.05e8 + 550000.3 * i + 1.0 / 3.0);
    r.has_doppler(true);
    r.doppler_hz(-3000.0 + 97.123 * i);
    r.has_cn0(true);
    r.cn0_dbhz(30.0 + std::fmod(0.7 * i, 20.0));
    r.has_lock_time(true);
    r.lock_time_s(0.001 * (i + 1) * 1000.5);
    r.has_std(true);
    r.pseudorange_std_m(0.5 + 0.01 * i);
    r.carrier_phase_std_cycles(0.004);
    r.doppler_std_hz(0.05 + 0.001 * i);
    r.pseudorange_lli(static_cast<std::uint8_t>(i % 2));
    r.carrier_phase_lli(static_cast<std::uint8_t>(i % 4));
    m.measurements().push_back(r);
  }
  return m;
}

// `count` GPS ephemerides (PRN 1..32, then again an hour later) with plausible, distinct values.
inline gnss::NavData SyntheticNav(int count) {
  gnss::NavData nav;
  for (int i = 0; i < count; ++i) {
    gnss::KeplerEphemeris e;
    e.sat = {gnss::Constellation::kGps, i % 32 + 1};
    e.toe = TestEpochTime() + 3600.0 * (i / 32);
    e.toc = e.toe;
    e.af0_s = -1.0e-4 + 3.3e-6 * i;
    e.af1_s_per_s = 1.1e-12 * (i - 16);
    e.iode = 10 + i;
    e.iodc = 10 + i;
    e.crs_m = 45.0625 + i;
    e.delta_n_rad_per_s = 4.5e-9;
    e.m0_rad = -3.0 + 0.19 * i;
    e.cuc_rad = 1.5e-6;
    e.eccentricity = 0.001 + 0.0007 * (i % 32);
    e.cus_rad = 8.1e-6;
    e.sqrt_a_sqrtm = 5153.6 + 0.01 * i;
    e.toe_sow_s = e.toe.Tow_s();
    e.cic_rad = -1.1e-7;
    e.omega0_rad = 2.0 - 0.11 * i;
    e.cis_rad = 9.3e-8;
    e.i0_rad = 0.96 + 0.001 * i;
    e.crc_m = 210.3125;
    e.omega_rad = 0.7 + 0.05 * i;
    e.omega_dot_rad_per_s = -8.0e-9;
    e.idot_rad_per_s = 2.1e-10;
    e.codes_on_l2 = 1;
    e.week = e.toe.Week();
    e.accuracy_m = 2.0;
    e.tgd_s = -1.1641532182693e-8;
    e.transmission_time_sow_s = e.toe_sow_s - 30.0;
    e.fit_interval_h = 4;
    nav.kepler[e.sat].push_back(e);
  }
  nav.gps_klobuchar = {{1.1176e-8, 7.4506e-9, -5.9605e-8, -5.9605e-8},
                       {9.0112e4, 1.6384e4, -1.9661e5, -6.5536e4},
                       true};
  nav.leap_seconds = 18;
  nav.Normalize();
  return nav;
}

}  // namespace canyon::dds::testing
