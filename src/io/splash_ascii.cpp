// SPLASH ASCII dump writer; format and its reasons are in splash_ascii.hpp.
#include "vdwsph/io/splash_ascii.hpp"

#include <charconv>
#include <stdexcept>
#include <string>
#include <vector>

#include "vdwsph/io/atomic_file.hpp"

namespace vdw::io {

namespace {

void append_number(std::string &out, double v) {
  char buf[40];
  // printf's %.16e: always a '.', which SPLASH's time detection needs, and 17 significant digits.
  // std::to_chars gives the same characters (checked on 4 million doubles) six times faster.
  const auto end = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific, 16).ptr;
  out.append(buf, end);
}

} // namespace

void write_splash_ascii(const std::filesystem::path &file, const Snapshot &s) {
  const std::array<const std::vector<double> *, 10> cols = {&s.x, &s.y,   &s.vx, &s.vy, &s.mass,
                                                            &s.h, &s.rho, &s.T,  &s.p,  &s.u};
  const std::size_t n = s.x.size();
  for (std::size_t c = 0; c < cols.size(); ++c) {
    if (cols[c]->size() != n) {
      throw std::invalid_argument("write_splash_ascii: Snapshot field '" +
                                  std::string(kSplashColumns[c]) + "' has " +
                                  std::to_string(cols[c]->size()) + " entries but 'x' has " +
                                  std::to_string(n) + " (writing '" + file.string() + "')");
    }
  }

  std::string out;
  out.reserve(256 + n * cols.size() * 24);
  out += "# ";
  append_number(out, s.time);
  out += " : time\n";
  out += "# vdwsph 0.1.0 SPLASH ASCII dump (2D periodic square of side box_length)\n";
  out += "# step: " + std::to_string(s.step) + "\n";
  out += "# N: " + std::to_string(n) + "\n";
  out += "# box_length: ";
  append_number(out, s.box_length);
  out += "\n#";
  for (const char *name : kSplashColumns) {
    out += " [ ";
    out += name;
    out += " ]";
  }
  out += '\n';
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      if (c > 0) {
        out += ' ';
      }
      append_number(out, (*cols[c])[i]);
    }
    out += '\n';
  }
  write_text_atomically(file, out);
}

} // namespace vdw::io
