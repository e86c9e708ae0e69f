// Build-time helper (not installed): renders the SVG icon to a square PNG of a given size,
//   vgt-svg2png input.svg output.png SIZE
// with Qt SVG's QSvgRenderer, so the PNG icon sizes need nothing beyond the Qt the project
// already builds with.
#include <QImage>
#include <QPainter>
#include <QSvgRenderer>

#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: vgt-svg2png input.svg output.png SIZE\n");
    return 2;
  }
  // Raster rendering into a QImage needs no QGuiApplication, hence no display and no
  // platform plugin at build time (the icon has no text, so no font database either).
  const int size = std::atoi(argv[3]);
  if (size < 1 || size > 4096) {
    std::fprintf(stderr, "vgt-svg2png: bad size '%s'\n", argv[3]);
    return 2;
  }
  QSvgRenderer renderer(QString::fromLocal8Bit(argv[1]));
  if (!renderer.isValid()) {
    std::fprintf(stderr, "vgt-svg2png: cannot read SVG '%s'\n", argv[1]);
    return 1;
  }
  QImage image(size, size, QImage::Format_ARGB32_Premultiplied);
  image.fill(Qt::transparent);
  {
    QPainter painter(&image);
    painter.setRenderHint(QPainter::Antialiasing);
    renderer.render(&painter, QRectF(0, 0, size, size));
  }
  if (!image.save(QString::fromLocal8Bit(argv[2]), "PNG")) {
    std::fprintf(stderr, "vgt-svg2png: cannot write '%s'\n", argv[2]);
    return 1;
  }
  return 0;
}
