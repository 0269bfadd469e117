// The driver's data files (the default case of `vdwsph study`), found relative to the program
// itself so that neither an installed nor a relocated tree needs the source folder.
#pragma once

#include <filesystem>

// <program folder>/<bindir-to-datadir>/vdwsph/default_drop.toml when installed, else the build
// tree's copy <program folder>/<datadir>/vdwsph/default_drop.toml; when neither exists, the
// installed location (so that a message names where the file was expected).
std::filesystem::path default_case_file();
