// `vdwsph theory finite-drop`: the finite-drop theory (docs/finite_drop_theory.md) of a grid of
// states, as a Markdown table on stdout.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

struct TheoryCommand {
  CLI::App *sub = nullptr;
  double N = 900.0, L = 60.0, K = 0.1, H = 6.24, dr = 0.0;
  bool korteweg_on_long_range = false;
  bool virial = false; // append the virial route's D and its parts
  std::vector<double> masses{0.4, 0.5, 0.7, 0.8, 1.0}, temperatures{0.3, 0.5, 0.7, 0.9, 1.1};
  std::vector<std::string> kernels{"lucy", "wendland-c2"};
  std::vector<std::string> sets;
  int run() const;
};

// Adds the subcommand to app; the options live in the returned object (keep it alive).
void add_theory_command(CLI::App &app, TheoryCommand &cmd);
