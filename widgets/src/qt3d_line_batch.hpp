#pragma once
// Hair-thin members of the Qt3D view (the floor grid, the path of {P}) as one line list in one
// vertex buffer: as entities of their own they would cost a transform, a material and a draw
// call each, and a long jog lays down hundreds of path segments.

#include <QByteArray>
#include <QColor>
#include <QVector3D>

namespace Qt3DCore {
class QAttribute;
class QBuffer;
class QEntity;
class QNode;
}  // namespace Qt3DCore
namespace Qt3DRender {
class QGeometryRenderer;
class QMaterial;
}  // namespace Qt3DRender

namespace vgt::gui {

class LineBatch {
 public:
  // The shaders' sources: widgets/resources/shaders/unlit_vertex_color.{vert,frag}.
  LineBatch(Qt3DCore::QEntity* parent, const QByteArray& vertexShader,
            const QByteArray& fragmentShader);

  void begin() { data_.resize(0); }
  void add(const QVector3D& a, const QVector3D& b, const QColor& c);
  // Uploads the lines added since begin(), unless they are the ones already uploaded.
  void end();

  Qt3DCore::QEntity* entity() const { return entity_; }

 private:
  Qt3DCore::QEntity* entity_ = nullptr;
  Qt3DCore::QBuffer* buffer_ = nullptr;
  Qt3DCore::QAttribute* position_ = nullptr;
  Qt3DCore::QAttribute* color_ = nullptr;
  Qt3DRender::QGeometryRenderer* renderer_ = nullptr;
  QByteArray data_, uploaded_;
};

}  // namespace vgt::gui
