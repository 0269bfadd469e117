// PNG plots of a snapshot and of its drop analysis, drawn by gnuplot (pngcairo terminal).
//
// Each plot NAME writes NAME.dat (the data) and NAME.gp (the script) into the output folder, then
// runs `gnuplot NAME.gp` there to make NAME.png. The .dat and .gp files are kept so that users can
// edit and re-plot. When gnuplot is not on PATH the data and script are still written and a
// std::runtime_error naming gnuplot is thrown (callers warn and go on).
//
// The density field is the SPH interpolant with each particle's own smoothing length,
//   rho(x) = Σ_j m_j W(|x - x_j|_periodic, h_j),   W = Lucy kernel, 5/(pi h^2)(1+3q)(1-q)^3,
// sampled at the centers of an n x n grid over the periodic box (paper Fig. 2, right column).
#pragma once

#include "vdwsph/analysis/drop_analysis.hpp"
#include "vdwsph/kernel.hpp"
#include "vdwsph/snapshot.hpp"
#include "vdwsph/thermo.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace vdw {

// True when a `gnuplot` executable is on PATH.
bool gnuplot_available();

// For other figure writers (the sweep report): the terminal and style shared by every plot, and
// the step that writes NAME.dat and NAME.gp into `dir` and runs gnuplot there (throws as above).
std::string plot_preamble(const std::string &name, int width, int height);
std::filesystem::path render_plot(const std::filesystem::path &dir, const std::string &name,
                                  const std::string &data, const std::string &script);

// Density on the cell centers ((i + 1/2) L/n, (k + 1/2) L/n); value(i, k) = values[k * n + i].
struct DensityGrid {
  int n = 0;
  double box_length = 0.0;
  std::vector<double> values;
  double cell() const { return box_length / n; }
  double operator()(int i, int k) const { return values[static_cast<std::size_t>(k) * n + i]; }
};

// SPH interpolation of the density field with the run's kernel (needs Snapshot.h). Throws
// std::invalid_argument for n < 1, missing/non-positive h or inconsistent arrays.
DensityGrid render_density_field(const Snapshot &snap, int n = 200,
                                 KernelType kernel = KernelType::lucy);

// Each returns the path of the PNG written. `name` is the file stem: letters, digits, '_', '-',
// '.' only (it goes into a shell command and a gnuplot script); the folder is created if missing.

// Particle positions colored by density; square box frame.
std::filesystem::path plot_particles(const Snapshot &snap, const std::filesystem::path &out_dir,
                                     const std::string &name = "particles");

// render_density_field drawn as an image with a color bar.
std::filesystem::path plot_density_field(const Snapshot &snap, const std::filesystem::path &out_dir,
                                         const std::string &name = "density_field", int n = 200,
                                         KernelType kernel = KernelType::lucy);

// rho, p, T against r in three panels; R_equimolar as a vertical line on the rho panel and the
// coexistence pressure at T_liquid as a horizontal line on the p panel (each when finite).
std::filesystem::path plot_profiles(const DropAnalysis &a, const std::filesystem::path &out_dir,
                                    const std::string &name = "profiles");

// Binodal and spinodal (T against rho) from the critical temperature down to below the drop's
// temperatures, the critical point, and the measured liquid and vapor states with error bars.
std::filesystem::path plot_phase_diagram(const DropAnalysis &a, const Thermodynamics &thermo,
                                         const std::filesystem::path &out_dir,
                                         const std::string &name = "phase_diagram");

} // namespace vdw
