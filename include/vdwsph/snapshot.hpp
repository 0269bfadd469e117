// One output frame of the particle system, as written to and read from disk.
//
// Plain arrays (structure of arrays), one entry per particle, with derived fields already
// evaluated, so that readers (analysis, ParaView, SPLASH) need no physics. `case_echo` holds the
// whole case as flat "section.key" -> value-as-text pairs, echoed into every file.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace vdw {

struct Snapshot {
  double time = 0.0;
  std::int64_t step = 0;
  double box_length = 0.0;      // periodic square [0, L)^2
  std::vector<double> x, y;     // positions (wrapped into the box)
  std::vector<double> vx, vy;   // velocities
  std::vector<double> rho;      // density, short-range kernel h (Eq. 10 with ADKE)
  std::vector<double> rho_long; // density with the long-range kernel H (Korteweg, cohesion)
  std::vector<double> T;        // temperature
  std::vector<double> p;        // full vdW pressure p(rho, T), Eq. 7
  std::vector<double> u;        // specific internal energy U, Eq. 8
  std::vector<double> h, H;     // smoothing lengths (short, long range)
  std::vector<double> mass;
  std::map<std::string, std::string> case_echo;

  std::size_t size() const { return x.size(); }
};

} // namespace vdw
