// Figures for the whole project through gnuplot: a figure is a table (written as CSV beside
// the image, so the numbers behind every plot can be checked and re-plotted) plus a
// description of what to draw. Images are PNG or SVG, rendered to a temporary name and
// renamed into place, so a failure never leaves a half-made image.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace icedrill::core {

struct PlotSeries {
  std::string title;
  std::size_t x_column = 0, y_column = 1;  // columns of the figure's table
  std::string style = "lines";             // lines | dashed | points | linespoints
};

struct Figure {
  enum class Kind { xy, contour, surface };
  Kind kind = Kind::xy;
  std::string title, xlabel, ylabel, zlabel;
  std::vector<std::string> columns;       // table header
  std::vector<std::vector<double>> rows;  // table rows (each as long as columns)
  std::vector<PlotSeries> series;         // what to draw for Kind::xy
  // Kind::contour and Kind::surface: columns 0, 1, 2 are x, y, z on a grid_nx × grid_ny
  // grid with x varying fastest.
  std::size_t grid_nx = 0, grid_ny = 0;
  int width = 800, height = 600;  // pixels (PNG) or points (SVG)
};

struct FigureFiles {
  std::filesystem::path csv, image;
};

// The CSV path written beside an image: same folder and stem, extension .csv.
std::filesystem::path figure_csv_path(const std::filesystem::path& image);

// Writes the figure's CSV (atomically, always complete) and then the image, whose format
// comes from the extension (.png or .svg). InputError for another extension or a figure
// whose rows do not match its columns; InputError "gnuplot not found ... apt-get install
// gnuplot-nox" when gnuplot is missing (the CSV is still written); InternalError when gnuplot
// fails (no image is left).
FigureFiles write_figure(const Figure& figure, const std::filesystem::path& image);

// The gnuplot executable: $ICEDRILL_GNUPLOT if set (empty result if that is not an
// executable file), else the first `gnuplot` on PATH; "" when there is none.
std::string find_gnuplot();

}  // namespace icedrill::core
