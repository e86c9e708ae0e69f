#include "vgt/widgets/truss_renderer.hpp"

#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QWheelEvent>
#include <QWidget>
#include <QtMath>

#include <algorithm>
#include <vector>

namespace vgt::gui {

namespace {

// The 2D fallback: the same scene projected with the same camera, drawn back to front.
class TrussCanvas final : public QWidget {
 public:
  TrussCanvas(QWidget* parent, TrussInput& input) : QWidget(parent), input_(input) {
    setMinimumSize(200, 150);
    setAttribute(Qt::WA_OpaquePaintEvent);
  }

  SceneContent content;
  CameraRig rig;

 protected:
  void paintEvent(QPaintEvent*) override {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(rect(), palette::background);
    const SceneContent& c = content;
    const QMatrix4x4 view = rig.view();
    const float focal =
        static_cast<float>(height()) / (2.0f * std::tan(qDegreesToRadians(rig.fovY) * 0.5f));
    struct Item {
      float depth;
      std::function<void()> draw;
    };
    std::vector<Item> items;
    auto depthOf = [&](const QVector3D& v) { return -(view.map(v)).z(); };
    auto colorOf = [](QColor col, float alpha) {
      col.setAlphaF(alpha);
      return col;
    };
    for (const auto& cy : c.cylinders) {
      const auto a = rig.project(cy.a, width(), height()), b = rig.project(cy.b, width(), height());
      if (!a || !b) continue;
      const float d = depthOf(0.5f * (cy.a + cy.b));
      if (d <= 0) continue;
      const auto w = static_cast<qreal>(std::max(1.0f, 2.0f * cy.radius * focal / d));
      const QColor col = colorOf(cy.color, cy.alpha);
      const QPointF pa = *a, pb = *b;
      items.push_back({d, [&p, pa, pb, w, col] {
                         p.setPen(QPen(col, w, Qt::SolidLine, Qt::RoundCap));
                         p.drawLine(pa, pb);
                       }});
    }
    for (const auto& s : c.spheres) {
      const auto q = rig.project(s.center, width(), height());
      const float d = depthOf(s.center);
      if (!q || d <= 0) continue;
      const auto r = static_cast<qreal>(std::max(1.5f, s.radius * focal / d));
      const QColor col = colorOf(s.color, s.alpha);
      const QPointF pc = *q;
      items.push_back({d - s.radius, [&p, pc, r, col] {
                         p.setPen(Qt::NoPen);
                         p.setBrush(col);
                         p.drawEllipse(pc, r, r);
                       }});
    }
    for (const auto& bx : c.boxes) {
      std::vector<QPointF> pts;
      for (int k = 0; k < 8; ++k) {
        const QVector3D corner =
            bx.center +
            bx.rotation.rotatedVector(0.5f * QVector3D(k & 1 ? bx.size.x() : -bx.size.x(),
                                                       k & 2 ? bx.size.y() : -bx.size.y(),
                                                       k & 4 ? bx.size.z() : -bx.size.z()));
        if (auto q = rig.project(corner, width(), height())) pts.push_back(*q);
      }
      if (pts.size() < 3) continue;
      // Convex hull (gift wrapping) of the projected corners.
      QPolygonF hull;
      std::size_t start = 0;
      for (std::size_t i = 1; i < pts.size(); ++i)
        if (pts[i].x() < pts[start].x()) start = i;
      std::size_t cur = start;
      do {
        hull << pts[cur];
        std::size_t next = (cur + 1) % pts.size();
        for (std::size_t i = 0; i < pts.size(); ++i) {
          const QPointF a = pts[next] - pts[cur], b = pts[i] - pts[cur];
          if (a.x() * b.y() - a.y() * b.x() < 0) next = i;
        }
        cur = next;
      } while (cur != start && hull.size() <= 8);
      const QColor col = colorOf(bx.color, bx.alpha);
      items.push_back({depthOf(bx.center) + bx.size.length() * 0.5f, [&p, hull, col] {
                         p.setPen(QPen(col.darker(130), 1));
                         p.setBrush(col);
                         p.drawPolygon(hull);
                       }});
    }
    std::stable_sort(items.begin(), items.end(),
                     [](const Item& a, const Item& b) { return a.depth > b.depth; });
    for (auto& it : items) it.draw();
  }
  void mousePressEvent(QMouseEvent* e) override { input_.handleMousePress(e->pos(), e->buttons()); }
  void mouseMoveEvent(QMouseEvent* e) override {
    input_.handleMouseMove(e->pos(), e->buttons(), e->modifiers());
  }
  void wheelEvent(QWheelEvent* e) override { input_.handleWheel(e->angleDelta().y() / 120.0); }

 private:
  TrussInput& input_;
};

class PainterRenderer final : public TrussRenderer {
 public:
  PainterRenderer(QWidget* parent, TrussInput& input) : canvas_(new TrussCanvas(parent, input)) {}

  QString name() const override { return QStringLiteral("2D fallback renderer"); }
  bool is3D() const override { return false; }
  QWidget* widget() const override { return canvas_; }
  void setScene(const SceneContent& content) override {
    canvas_->content = content;
    canvas_->update();
  }
  void setCamera(const CameraRig& rig) override {
    canvas_->rig = rig;
    canvas_->update();
  }
  void capture(std::function<void(const QImage&)> done) override {
    done(canvas_->grab().toImage());
  }
  double framesPerSecond() const override { return 0.0; }

 private:
  TrussCanvas* canvas_;  // owned by its parent widget
};

}  // namespace

std::unique_ptr<TrussRenderer> makePainterRenderer(QWidget* parent, TrussInput& input) {
  return std::make_unique<PainterRenderer>(parent, input);
}

}  // namespace vgt::gui
