// The real-data sets of ../shared/data that tests and benchmarks read, named once. Paths are
// relative to the shared-data folder (see each folder's NOTES.md for provenance and truth).
#pragma once

#include <string>
#include <vector>

namespace canyon::testing {

// SLAC CORS station, RINEX 2.11 (GPS + GLONASS + Galileo records), 30 s, 241 epochs.
inline const std::string kSlacObs = "slac-static-2021/slac1180.21o";
inline const std::string kSlacNav = "slac-static-2021/brdc1180.21n";
// Station position from the RINEX header (NOTES.md), ECEF m.
inline constexpr double kSlacTruthEcef[3] = {-2703115.2660, -4291768.3440, 3854247.9550};

// GEONET 0759, RINEX 2.10 with splice events, 30 s, 120 epochs.
inline const std::string kGeonet0759Obs = "geonet-baseline-2005/07590920.05o";
inline const std::string kGeonet0759Nav = "geonet-baseline-2005/07590920.05n";
// RTKLIB's fixed static solution of 0759 against 3040 (the issue), ECEF m.
inline constexpr double kGeonet0759TruthEcef[3] = {-3976219.1880, 3382371.6059, 3652511.1427};

// Hong Kong TST, static u-blox F9P, RINEX 3.02 mixed, 1 Hz, 986 epochs, and the HKSC broadcast
// files of hours 02 and 03 (GPS, GLONASS, Galileo, BeiDou).
inline const std::string kHkTstObs = "hk-tst-f9p-static-2020/2020_06_03_TST_03.obs";
inline const std::vector<std::string> kHkTstNavs = {"hk-tst-f9p-static-2020/hksc155c.20n",
                                                    "hk-tst-f9p-static-2020/hksc155c.20g",
                                                    "hk-tst-f9p-static-2020/hksc155c.20l",
                                                    "hk-tst-f9p-static-2020/hksc155c.20b",
                                                    "hk-tst-f9p-static-2020/hksc155d.20n",
                                                    "hk-tst-f9p-static-2020/hksc155d.20g",
                                                    "hk-tst-f9p-static-2020/hksc155d.20l",
                                                    "hk-tst-f9p-static-2020/hksc155d.20b"};
// groundTruth_TST.csv: latitude, longitude (deg), ellipsoidal height (m).
inline constexpr double kHkTstTruthLatDeg = 22.299915404;
inline constexpr double kHkTstTruthLonDeg = 114.177707462;
inline constexpr double kHkTstTruthHeightM = 4.890;

// Kowloon, 2021-06-10: the HKSC CORS base (RINEX 3.04 by RTKCONV demo5 b34k, G/R/E/C, 1 Hz,
// 205 epochs; five SYS / PHASE SHIFT records name a signal and leave the correction blank) and
// its mixed navigation file.
inline const std::string kKowloonBaseObs = "hk-kowloon-f9p-rtk-2021/hksc1610.obs";
inline const std::string kKowloonNav = "hk-kowloon-f9p-rtk-2021/hksc1610.nav";
// The base's APPROX POSITION XYZ (NOTES.md), ECEF m: a CORS station's published coordinates.
inline constexpr double kKowloonBaseEcef[3] = {-2414266.9197, 5386768.9868, 2407460.0314};

// Receiver logs of receiver-formats/ (NOTES.md: provenance, the convbin commands, the quirks).
struct ReceiverSample {
  std::string rel;           // path under the shared-data folder
  std::string stem;          // output name
  std::string convbin_format;  // convbin -r
  std::string convbin_tr;    // convbin -tr (RTCM: the approximate time), "" for UBX
  std::string date;          // the log's first day (YYYY-MM-DD), for --date
  bool gzipped = false;      // published compressed: tests gunzip a copy into a temp folder
};
inline const std::vector<ReceiverSample>& UbxSamples() {
  static const std::vector<ReceiverSample> k = {
      {"receiver-formats/ubx/pygnssutils/pygpsdata_testobsnavdata.log", "pygpsdata_testobsnavdata",
       "ubx", "", "2026-04-13"},
      {"receiver-formats/ubx/pygnssutils/pygpsdata_testobsdata.log", "pygpsdata_testobsdata",
       "ubx", "", "2026-04-10"},
      {"receiver-formats/ubx/nav-solutions-data/F9T-L2-5min.ubx", "F9T-L2-5min", "ubx", "",
       "2025-08-11"},
      {"receiver-formats/ubx/nav-solutions-data/16dBatt_no_interference_coldstart.ubx.gz",
       "16dBatt_no_interference_coldstart", "ubx", "", "2025-04-25", true},
      {"receiver-formats/ubx/pyubx2/pygpsdata-RXMRAWX.log", "pygpsdata-RXMRAWX", "ubx", "",
       "2024-08-13"},
      {"receiver-formats/ubx/rtklib/ubx_20080526.ubx", "ubx_20080526", "ubx", "", "2008-05-26"},
  };
  return k;
}
inline const std::vector<ReceiverSample>& RtcmSamples() {
  static const std::vector<ReceiverSample> k = {
      {"receiver-formats/rtcm/rtklib/GMSD7_20121014.rtcm3", "GMSD7_20121014", "rtcm3",
       "2012/10/13 23:59:00", "2012-10-13"},
      {"receiver-formats/rtcm/gnss-converters/20190120_1956_rover.023", "20190120_1956_rover",
       "rtcm3", "2019/01/20 21:00:00", "2019-01-20"},
      {"receiver-formats/rtcm/gnss-converters/week-rollover-STR24.rtcm3", "week-rollover-STR24",
       "rtcm3", "2018/07/14 23:50:00", "2018-07-14"},
      {"receiver-formats/rtcm/pygnssutils/pygpsdata-rtcm3.log", "pygpsdata-rtcm3", "rtcm3",
       "2022/02/08 08:42:00", "2022-02-08"},
      {"receiver-formats/rtcm/pyrtcm/pygpsdata-NTRIP-USCL00CHL0.log", "pygpsdata-NTRIP-USCL00CHL0",
       "rtcm3", "2024/03/13 16:35:00", "2024-03-13"},
  };
  return k;
}
inline const std::string kPixel4Log =
    "receiver-formats/android/2020-05-14-US-MTV-1_Pixel4/Pixel4_GnssLog.txt";
inline const std::string kPixel4Nav = "receiver-formats/android/2020-05-14-US-MTV-1_Pixel4/brdc1350.20n";
inline const std::string kPixel4Truth =
    "receiver-formats/android/2020-05-14-US-MTV-1_Pixel4/Pixel4_ground_truth.csv";
inline const std::string kPixel7Log =
    "receiver-formats/android/2023-09-07-18-59-us-ca_pixel7pro/gnss_log.txt";
inline const std::string kPixel7DeviceGnss =
    "receiver-formats/android/2023-09-07-18-59-us-ca_pixel7pro/device_gnss.csv";
inline const std::string kPixel7Truth =
    "receiver-formats/android/2023-09-07-18-59-us-ca_pixel7pro/ground_truth.csv";

}  // namespace canyon::testing
