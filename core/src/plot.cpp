#include "icedrill/core/plot.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "icedrill/core/atomic_file.h"
#include "icedrill/core/csv.h"
#include "icedrill/core/error.h"

namespace icedrill::core {
namespace fs = std::filesystem;
namespace {

bool is_executable(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

// A gnuplot single-quoted string ('' stands for one quote).
std::string gq(const std::string& s) {
  std::string r = "'";
  for (char c : s) {
    if (c == '\'')
      r += "''";
    else if (c == '\n')
      r += ' ';
    else
      r += c;
  }
  return r + "'";
}

// A shell single-quoted word.
std::string sq(const std::string& s) {
  std::string r = "'";
  for (char c : s) {
    if (c == '\'')
      r += "'\\''";
    else
      r += c;
  }
  return r + "'";
}

std::string number(double v) {
  if (!std::isfinite(v)) return "NaN";
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

std::string dash_style(const std::string& style) {
  if (style == "dashed") return "with lines dashtype 2";
  if (style == "points") return "with points pointtype 7";
  if (style == "linespoints") return "with linespoints pointtype 7";
  return "with lines";
}

std::string script_for(const Figure& f, const std::string& terminal, const fs::path& out,
                       const fs::path& data) {
  std::ostringstream s;
  s << "set terminal " << terminal << " size " << f.width << "," << f.height << "\n";
  s << "set output " << gq(out.string()) << "\n";
  s << "set termoption noenhanced\n";  // term names like Kp^2 are text, not markup
  s << "set title " << gq(f.title) << "\nset xlabel " << gq(f.xlabel) << "\nset ylabel "
    << gq(f.ylabel) << "\n";
  s << "set grid\nset key outside right top\n";
  if (f.kind == Figure::Kind::xy) {
    s << "plot ";
    for (std::size_t i = 0; i < f.series.size(); ++i) {
      const auto& ser = f.series[i];
      s << (i ? ", \\\n     " : "") << gq(data.string()) << " using " << ser.x_column + 1 << ":"
        << ser.y_column + 1 << " " << dash_style(ser.style) << " title " << gq(ser.title);
    }
    s << "\n";
  } else {
    s << "set zlabel " << gq(f.zlabel) << " rotate parallel\n";
    s << "set cblabel " << gq(f.zlabel) << "\nset key off\n";
    if (f.kind == Figure::Kind::contour) {
      s << "set view map\nset pm3d at b\nset contour base\nset cntrparam levels 12\n"
           "unset surface\n"
        << "splot " << gq(data.string()) << " using 1:2:3 with pm3d, " << gq(data.string())
        << " using 1:2:3 with lines lc rgb 'black'\n";
    } else {
      s << "set pm3d\nset view 60,30\nset contour base\nset cntrparam levels 10\n"
        << "splot " << gq(data.string()) << " using 1:2:3 with pm3d\n";
    }
  }
  return s.str();
}

// Runs gnuplot on a script; returns its exit status and the first line of its stderr.
int run_gnuplot(const std::string& gp, const fs::path& script, std::string& err_line) {
  const fs::path err = temp_path_for(script.string() + ".err");
  const std::string cmd = sq(gp) + " " + sq(script.string()) + " >/dev/null 2>" + sq(err.string());
  const int status = std::system(cmd.c_str());
  std::ifstream in(err);
  std::string line, all;
  while (std::getline(in, line))
    if (!line.empty() && all.empty()) all = line;
  in.close();
  discard_temp(err);
  err_line = all;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

fs::path figure_csv_path(const fs::path& image) {
  fs::path p = image;
  p.replace_extension(".csv");
  return p;
}

std::string find_gnuplot() {
  if (const char* env = std::getenv("ICEDRILL_GNUPLOT")) {
    return is_executable(env) ? std::string(env) : std::string();
  }
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path cand = fs::path(dir) / "gnuplot";
    if (is_executable(cand)) return cand.string();
  }
  return "";
}

FigureFiles write_figure(const Figure& f, const fs::path& image) {
  const std::string ext = image.extension().string();
  if (ext != ".png" && ext != ".svg") {
    throw InputError("unsupported image type '" + ext + "'", image.string(),
                     "name the output .png or .svg");
  }
  for (std::size_t r = 0; r < f.rows.size(); ++r) {
    if (f.rows[r].size() != f.columns.size()) {
      throw InternalError("figure table row " + std::to_string(r) + " has " +
                          std::to_string(f.rows[r].size()) + " cells for " +
                          std::to_string(f.columns.size()) + " columns");
    }
  }
  if (f.kind != Figure::Kind::xy && f.grid_nx * f.grid_ny != f.rows.size()) {
    throw InternalError("figure grid size does not match its rows");
  }
  FigureFiles files{figure_csv_path(image), image};
  // 1. The data, complete, whatever happens to the image.
  CsvTable t;
  t.header = f.columns;
  for (const auto& row : f.rows) {
    std::vector<std::string> cells;
    for (double v : row) cells.push_back(number(v));
    t.rows.push_back(cells);
  }
  write_file_atomic(files.csv, to_csv(t));
  // 2. The image.
  const std::string gp = find_gnuplot();
  if (gp.empty()) {
    throw InputError("gnuplot not found, so " + image.string() + " was not drawn (its data is in " +
                         files.csv.string() + ")",
                     std::getenv("ICEDRILL_GNUPLOT") ? "ICEDRILL_GNUPLOT" : "PATH",
                     "install it with 'apt-get install gnuplot-nox'");
  }
  const fs::path data = temp_path_for(image.string() + ".dat");
  const fs::path script = temp_path_for(image.string() + ".gp");
  const fs::path out = temp_path_for(image);
  struct Cleanup {
    std::vector<fs::path> paths;
    ~Cleanup() {
      for (const auto& p : paths) discard_temp(p);
    }
  } cleanup{{data, script, out}};
  {
    std::ofstream d(data);
    for (std::size_t r = 0; r < f.rows.size(); ++r) {
      for (std::size_t c = 0; c < f.rows[r].size(); ++c)
        d << (c ? " " : "") << number(f.rows[r][c]);
      d << "\n";
      // gnuplot reads a grid as scan lines separated by blank lines.
      if (f.kind != Figure::Kind::xy && (r + 1) % f.grid_nx == 0) d << "\n";
    }
    if (!d) throw InternalError("could not write " + data.string());
  }
  const std::vector<std::string> terminals = ext == ".svg"
                                                 ? std::vector<std::string>{"svg dynamic"}
                                                 : std::vector<std::string>{"pngcairo", "png"};
  std::string err;
  for (const auto& term : terminals) {
    {
      std::ofstream s(script);
      s << script_for(f, term, out, data);
    }
    discard_temp(out);
    const int rc = run_gnuplot(gp, script, err);
    std::error_code ec;
    if (rc == 0 && fs::exists(out, ec) && fs::file_size(out, ec) > 0) {
      commit_temp(out, image);
      return files;
    }
  }
  throw InternalError("gnuplot failed to draw " + image.string() + ": " + err);
}

}  // namespace icedrill::core
