#pragma once
// Pictures are drawn by gnuplot (Debian's gnuplot-nox, pngcairo and svg terminals). A plot is a
// gnuplot script; this runs it and checks that every promised output file was written.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace qbal::cli {

// A gnuplot string literal (double-quoted, escaped; newlines become line breaks).
std::string gnuplot_quote(std::string_view text);

// Where a picture goes and how large it is: every picture is written as a PNG and an SVG alike.
struct PictureFiles {
  std::filesystem::path png, svg;
  int width_px = 0, height_px = 0;
  int font_pt = 12;
};

// Every picture's script: `settings` (axes, labels, datablocks) then `body` (the plot commands),
// drawn once into the PNG and once into the SVG, with the same size and font. Each pass starts from
// `reset` and the settings: a body that changes settings (a multiplot's panels) would otherwise
// draw the SVG with the last panel's, and replot repeats only a body's last plot command.
std::string png_and_svg(const PictureFiles& files, std::string_view settings, std::string_view body);

// The script of one figure of comma-separated data (a CSV qbal wrote) with UTF-8 text, in the font
// every figure shares: png_and_svg with those settings first.
std::string csv_picture_script(const std::filesystem::path& png, const std::filesystem::path& svg, int width_px,
                               int height_px, std::string_view settings, std::string_view body);

// The line every figure carries at its bottom left: "qbal VERSION · `text`" (where its data are).
std::string footnote_label(std::string_view text);

// True when a `gnuplot` executable is on PATH.
bool gnuplot_available();

// Runs `script` (its own `set output` lines name the files), then checks each of `outputs` exists
// and is non-empty. Scripts should write to temporary names and the caller renames them (see
// atomic_file.hpp) so that a failed plot leaves nothing behind. Throws std::runtime_error with
// gnuplot's stderr on failure.
void run_gnuplot(const std::string& script, const std::vector<std::filesystem::path>& outputs);

}  // namespace qbal::cli
