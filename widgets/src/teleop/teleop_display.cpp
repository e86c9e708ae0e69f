#include "vgt/widgets/teleop/teleop_display.hpp"

#include <QPainter>

#include <cmath>

namespace vgt::gui {

namespace {

const char* const kNames[6] = {"x", "y", "z", "rx", "ry", "rz"};

}  // namespace

TeleopDisplay::TeleopDisplay(QWidget* parent) : QWidget(parent) {
  setObjectName("teleopDisplay");
  setMinimumSize(240, 200);
}

QString TeleopDisplay::headline(const TeleopSample& s) {
  if (!s.live) return s.status.isEmpty() ? tr("no input device") : s.status;
  QString state;
  switch (s.gate) {
    case teleop::GateState::Idle:
      state = tr("hold the enabling control to move");
      break;
    case teleop::GateState::AwaitNeutral:
      state = tr("let the device return to neutral");
      break;
    case teleop::GateState::Ready:
      state = tr("enabled, at neutral");
      break;
    case teleop::GateState::Jogging:
      state = tr("jogging");
      break;
    case teleop::GateState::MustRelease:
      state = tr("release the enabling control and press it again");
      break;
  }
  return s.status + " — " + state;
}

void TeleopDisplay::setSample(const TeleopSample& s) {
  sample_ = s;
  update();
}

void TeleopDisplay::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  const QFontMetrics fm = p.fontMetrics();
  const int line = fm.height();
  p.setPen(palette().color(QPalette::WindowText));
  p.drawText(QRect(4, 2, width() - 8, line), Qt::AlignLeft | Qt::AlignVCenter,
             fm.elidedText(headline(sample_), Qt::ElideRight, width() - 8));
  p.setPen(QColor(110, 110, 110));
  p.drawText(QRect(4, line + 4, width() - 8, line), Qt::AlignLeft | Qt::AlignVCenter,
             fm.elidedText(tr("grey: deflection, green: sent; right: not followed "
                              "(in/s, deg/s)"),
                           Qt::ElideRight, width() - 8));
  const int top = 2 * line + 10;
  const int labelW = fm.horizontalAdvance("rx") + 8;
  const int numW = fm.horizontalAdvance("−00.00") + 8;
  const int rowH = std::max(line + 6, (height() - top - 4) / 6);
  const int barX = labelW, barW = width() - labelW - numW - 8;
  const int mid = barX + barW / 2;
  for (int c = 0; c < 6; ++c) {
    const int y = top + c * rowH;
    p.setPen(palette().color(QPalette::WindowText));
    p.drawText(QRect(2, y, labelW, rowH), Qt::AlignLeft | Qt::AlignVCenter, kNames[c]);
    p.setPen(QColor(160, 160, 160));
    p.drawRect(barX, y + 2, barW, rowH - 4);
    p.drawLine(mid, y + 2, mid, y + rowH - 2);
    const auto bar = [&](double v, int inset, const QColor& color) {
      const int w = static_cast<int>(std::lround(std::clamp(v, -1.0, 1.0) * (barW / 2.0)));
      p.fillRect(QRect(w >= 0 ? mid : mid + w, y + 2 + inset, std::abs(w), rowH - 4 - 2 * inset),
                 color);
    };
    bar(sample_.raw[c], 2, QColor(150, 150, 150));
    bar(sample_.commanded[c], (rowH - 4) / 3, QColor(40, 170, 60));
    // {P}'s unfollowed twist in the core's units, angles shown in degrees per second.
    const double u = c < 3 ? sample_.unfollowed[c] : radToDeg(sample_.unfollowed[c]);
    p.setPen(std::abs(u) > 1e-3 ? QColor(200, 30, 30) : palette().color(QPalette::WindowText));
    p.drawText(QRect(width() - numW - 4, y, numW, rowH), Qt::AlignRight | Qt::AlignVCenter,
               QString::number(u, 'f', 2));
  }
}

}  // namespace vgt::gui
