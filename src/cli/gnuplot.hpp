#pragma once
// Pictures are drawn by gnuplot (Debian's gnuplot-nox, pngcairo and svg terminals). A plot is a
// gnuplot script; this runs it and checks that every promised output file was written.
#include <filesystem>
#include <string>
#include <vector>

namespace qbal::cli {

// True when a `gnuplot` executable is on PATH.
bool gnuplot_available();

// Runs `script` (its own `set output` lines name the files), then checks each of `outputs` exists
// and is non-empty. Scripts should write to temporary names and the caller renames them (see
// atomic_file.hpp) so that a failed plot leaves nothing behind. Throws std::runtime_error with
// gnuplot's stderr on failure.
void run_gnuplot(const std::string& script, const std::vector<std::filesystem::path>& outputs);

}  // namespace qbal::cli
