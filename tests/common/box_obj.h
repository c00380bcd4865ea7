// A box as an OBJ file for the CLI tests: 10 m east of the origin (west face x = 10, y in
// [-50, 50]), 30 m high, whose header names its origin (22.3, 114.17, 0 m) the way kml2obj.py
// and canyon's OBJ writer do.
#pragma once

#include <filesystem>
#include <fstream>

namespace canyon::testing {

inline void WriteBoxObj(const std::filesystem::path& path) {
  std::ofstream obj(path);
  obj << "# local ENU frame: x=East y=North z=Up [m]; origin lat0=22.3 lon0=114.17 h=0 "
         "(WGS84 ellipsoid)\n"
         "o box\n"
         "v 10 -50 0\nv 40 -50 0\nv 40 50 0\nv 10 50 0\n"
         "v 10 -50 30\nv 40 -50 30\nv 40 50 30\nv 10 50 30\n"
         "f 1 4 8\nf 1 8 5\nf 2 3 7\nf 2 7 6\nf 1 2 6\nf 1 6 5\nf 4 3 7\nf 4 7 8\n"
         "f 5 6 7\nf 5 7 8\n";
}

}  // namespace canyon::testing
