#pragma once
// Every lit shape of the Qt3D view (truss members, nodes, the cell, the ghost, the triads) as
// one indexed triangle list in one vertex buffer, rebuilt on the CPU per snapshot. As entities
// of their own (a transform and a material each) the SERS and its cell were some 200 entities,
// and Qt3D's per-entity work per frame, not the pixels, held llvmpipe under 60 fps.

#include <QByteArray>
#include <QColor>
#include <QQuaternion>
#include <QVector3D>

#include <cstdint>
#include <vector>

namespace Qt3DCore {
class QAttribute;
class QBuffer;
class QComponent;
class QEntity;
}  // namespace Qt3DCore
namespace Qt3DRender {
class QGeometryRenderer;
class QMaterial;
}  // namespace Qt3DRender

namespace vgt::gui {

class MeshBatch {
 public:
  // `material` shades the vertices' own colours (lit_vertex_color.{vert,frag}); `layer`
  // selects the branch of the frame graph that draws this batch (opaque, or translucent after
  // it).
  MeshBatch(Qt3DCore::QEntity* parent, Qt3DRender::QMaterial* material,
            Qt3DCore::QComponent* layer);

  void begin();
  // A cylinder of radius r on the segment a-b (open: the nodes' spheres close the members).
  void addCylinder(const QVector3D& a, const QVector3D& b, float r, const QColor& c, float alpha);
  void addSphere(const QVector3D& centre, float r, const QColor& c, float alpha);
  // size: the edge lengths along the box's own axes, turned by `rotation`.
  void addBox(const QVector3D& centre, const QVector3D& size, const QQuaternion& rotation,
              const QColor& c, float alpha);
  // Uploads what was added since begin(), unless it is what is already uploaded.
  void end();

  std::size_t vertexCount() const { return vertices_.size() / kFloatsPerVertex; }

 private:
  static constexpr std::size_t kFloatsPerVertex = 10;  // position, normal, RGBA
  void vertex(const QVector3D& p, const QVector3D& n, const float rgba[4]);

  Qt3DCore::QEntity* entity_ = nullptr;
  Qt3DCore::QBuffer* vertexBuffer_ = nullptr;
  Qt3DCore::QBuffer* indexBuffer_ = nullptr;
  Qt3DCore::QAttribute* position_ = nullptr;
  Qt3DCore::QAttribute* normal_ = nullptr;
  Qt3DCore::QAttribute* color_ = nullptr;
  Qt3DCore::QAttribute* index_ = nullptr;
  Qt3DRender::QGeometryRenderer* renderer_ = nullptr;
  std::vector<float> vertices_;
  std::vector<std::uint32_t> indices_;
  QByteArray uploadedVertices_, uploadedIndices_;
};

// The material of a MeshBatch: per-vertex colour and alpha, lit by a headlight and a fixed
// sun. `translucent`: blended over what is drawn, depth-tested but not writing depth, so the
// cell never hides the truss behind it.
Qt3DRender::QMaterial* litVertexColorMaterial(Qt3DCore::QEntity* parent,
                                              const QByteArray& vertexShader,
                                              const QByteArray& fragmentShader, bool translucent);

}  // namespace vgt::gui
