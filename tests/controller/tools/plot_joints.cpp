// vgt-plot-joints: PNG plot of the real joints of one or more `jog` CSV runs against their
// limits, one panel per real joint (docs/paper-run.md). Uses QPainter on a QImage with the
// offscreen platform, so it runs headless.
//
//   vgt-plot-joints --config sers-8dof --out plot.png --title T run1.csv[:label] run2.csv[:label]
#include "vgt/config.hpp"

#include <QColor>
#include <QFont>
#include <QGuiApplication>
#include <QImage>
#include <QPainter>
#include <QPen>
#include <QString>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Run {
  std::string label;
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
};

Run readCsv(const std::string& spec) {
  Run r;
  std::string path = spec;
  const auto colon = spec.rfind(':');
  if (colon != std::string::npos) {
    path = spec.substr(0, colon);
    r.label = spec.substr(colon + 1);
  } else {
    r.label = path;
  }
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) r.header.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) row.push_back(std::stod(cell));
    if (row.size() == r.header.size()) r.rows.push_back(row);
  }
  return r;
}

// A column by its name without the unit ("L.L11" finds "L.L11[in]").
int column(const Run& r, const std::string& name) {
  const auto it = std::find_if(r.header.begin(), r.header.end(), [&](const std::string& h) {
    return h.substr(0, h.find('[')) == name;
  });
  return it == r.header.end() ? -1 : static_cast<int>(it - r.header.begin());
}

}  // namespace

int main(int argc, char** argv) {
  setenv("QT_QPA_PLATFORM", "offscreen", 0);
  QGuiApplication app(argc, argv);
  std::string config = "sers-8dof", out = "joints.png", title;
  std::vector<std::string> inputs;
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    if (s == "--config" && a + 1 < argc)
      config = argv[++a];
    else if (s == "--out" && a + 1 < argc)
      out = argv[++a];
    else if (s == "--title" && a + 1 < argc)
      title = argv[++a];
    else
      inputs.push_back(s);
  }
  if (inputs.empty()) {
    std::cerr << "usage: vgt-plot-joints [--config NAME] [--out FILE.png] [--title T] "
                 "run.csv[:label]...\n";
    return 2;
  }
  try {
    const auto m = vgt::loadManipulator(config);
    std::vector<Run> runs;
    for (const auto& in : inputs) runs.push_back(readCsv(in));
    const int n = m->realDof();
    const int cols = 4, rowsN = (n + cols - 1) / cols;
    const int pw = 420, ph = 260, top = title.empty() ? 40 : 70;
    QImage img(cols * pw, top + rowsN * ph, QImage::Format_RGB32);
    img.fill(Qt::white);
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    const QColor colours[] = {QColor(200, 40, 40), QColor(30, 90, 200), QColor(20, 150, 60),
                              QColor(150, 60, 170)};
    QFont f = p.font();
    f.setPixelSize(15);
    p.setFont(f);
    if (!title.empty()) {
      QFont tf = f;
      tf.setPixelSize(20);
      tf.setBold(true);
      p.setFont(tf);
      p.drawText(QRect(0, 5, img.width(), 30), Qt::AlignCenter, QString::fromStdString(title));
      p.setFont(f);
    }
    // Legend.
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const int x = 20 + static_cast<int>(k) * 380, y = top - 22;
      p.setPen(QPen(colours[k % 4], 3));
      p.drawLine(x, y, x + 30, y);
      p.setPen(Qt::black);
      p.drawText(x + 36, y + 5, QString::fromStdString(runs[k].label));
    }
    double tMax = 0.0;
    for (const auto& r : runs)
      if (!r.rows.empty()) tMax = std::max(tMax, r.rows.back()[0]);
    if (tMax <= 0.0) tMax = 1.0;
    for (int j = 0; j < n; ++j) {
      const std::string name = m->realNames()[static_cast<std::size_t>(j)];
      const bool angle = m->realIsAngle(j);
      const double lo = angle ? vgt::radToDeg(m->realMin()[j]) : m->realMin()[j];
      const double hi = angle ? vgt::radToDeg(m->realMax()[j]) : m->realMax()[j];
      // The vertical range: the limits plus the data, with a margin.
      double vmin = lo, vmax = hi;
      for (const auto& r : runs) {
        const int c = column(r, "L." + name);
        if (c < 0) continue;
        for (const auto& row : r.rows) {
          vmin = std::min(vmin, row[static_cast<std::size_t>(c)]);
          vmax = std::max(vmax, row[static_cast<std::size_t>(c)]);
        }
      }
      const double pad = 0.08 * (vmax - vmin + 1e-9);
      vmin -= pad;
      vmax += pad;
      const int ox = (j % cols) * pw, oy = top + (j / cols) * ph;
      const QRect plot(ox + 60, oy + 30, pw - 80, ph - 70);
      p.setPen(QPen(Qt::black, 1));
      p.drawRect(plot);
      p.drawText(QRect(ox, oy + 4, pw, 24), Qt::AlignCenter,
                 QString::fromStdString(name + (angle ? " [deg]" : " [in]")));
      auto X = [&](double t) { return plot.left() + t / tMax * plot.width(); };
      auto Y = [&](double v) { return plot.bottom() - (v - vmin) / (vmax - vmin) * plot.height(); };
      // Limits: dashed grey, labelled.
      p.setPen(QPen(QColor(90, 90, 90), 2, Qt::DashLine));
      p.drawLine(QPointF(plot.left(), Y(lo)), QPointF(plot.right(), Y(lo)));
      p.drawLine(QPointF(plot.left(), Y(hi)), QPointF(plot.right(), Y(hi)));
      p.setPen(QColor(60, 60, 60));
      p.drawText(QRectF(ox, Y(hi) - 9, 56, 18), Qt::AlignRight | Qt::AlignVCenter,
                 QString::number(hi, 'g', 4));
      p.drawText(QRectF(ox, Y(lo) - 9, 56, 18), Qt::AlignRight | Qt::AlignVCenter,
                 QString::number(lo, 'g', 4));
      p.drawText(QRectF(plot.left(), plot.bottom() + 4, plot.width(), 18), Qt::AlignLeft, "0");
      p.drawText(QRectF(plot.left(), plot.bottom() + 4, plot.width(), 18), Qt::AlignRight,
                 QString::number(tMax, 'f', 2) + " s");
      // Last run first, so that the first run (e.g. the shorter paper run) stays visible on top
      // where the runs coincide.
      for (std::size_t kk = runs.size(); kk-- > 0;) {
        const std::size_t k = kk;
        const int c = column(runs[k], "L." + name);
        if (c < 0) continue;
        p.setPen(QPen(colours[k % 4], 2));
        const auto& rows = runs[k].rows;
        for (std::size_t i = 1; i < rows.size(); ++i)
          p.drawLine(QPointF(X(rows[i - 1][0]), Y(rows[i - 1][static_cast<std::size_t>(c)])),
                     QPointF(X(rows[i][0]), Y(rows[i][static_cast<std::size_t>(c)])));
      }
    }
    p.end();
    if (!img.save(QString::fromStdString(out), "PNG"))
      throw std::runtime_error("cannot write " + out);
  } catch (const std::exception& e) {
    std::cerr << "vgt-plot-joints: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
