#include "qt3d_line_batch.hpp"

#include "qt3d_material.hpp"

#include <Qt3DCore/QAttribute>
#include <Qt3DCore/QBuffer>
#include <Qt3DCore/QEntity>
#include <Qt3DCore/QGeometry>
#include <Qt3DRender/QGeometryRenderer>
#include <Qt3DRender/QLineWidth>
#include <Qt3DRender/QMaterial>
#include <Qt3DRender/QRenderPass>

namespace vgt::gui {

namespace {

// Qt3DExtras' per-vertex-colour material lights its colours with the vertex normals, and
// lines have none: they came out dark. Lines take their colour as it is, two pixels wide
// (one pixel is a thread too dim to see on the dark background).
Qt3DRender::QMaterial* unlitVertexColorMaterial(Qt3DCore::QNode* parent,
                                                const QByteArray& vertexShader,
                                                const QByteArray& fragmentShader) {
  const ShaderMaterial m = shaderMaterial(parent, vertexShader, fragmentShader);
  auto* width = new Qt3DRender::QLineWidth(m.pass);
  width->setValue(2.0f);
  m.pass->addRenderState(width);
  return m.material;
}

}  // namespace

LineBatch::LineBatch(Qt3DCore::QEntity* parent, const QByteArray& vertexShader,
                     const QByteArray& fragmentShader) {
  entity_ = new Qt3DCore::QEntity(parent);
  auto* geometry = new Qt3DCore::QGeometry(entity_);
  buffer_ = new Qt3DCore::QBuffer(geometry);
  const uint stride = sizeof(float) * 6;
  position_ =
      new Qt3DCore::QAttribute(buffer_, Qt3DCore::QAttribute::defaultPositionAttributeName(),
                               Qt3DCore::QAttribute::Float, 3, 0, 0, stride, geometry);
  color_ = new Qt3DCore::QAttribute(buffer_, Qt3DCore::QAttribute::defaultColorAttributeName(),
                                    Qt3DCore::QAttribute::Float, 3, 0, sizeof(float) * 3, stride,
                                    geometry);
  geometry->addAttribute(position_);
  geometry->addAttribute(color_);
  renderer_ = new Qt3DRender::QGeometryRenderer(entity_);
  renderer_->setGeometry(geometry);
  renderer_->setPrimitiveType(Qt3DRender::QGeometryRenderer::Lines);
  entity_->addComponent(renderer_);
  entity_->addComponent(unlitVertexColorMaterial(entity_, vertexShader, fragmentShader));
}

void LineBatch::add(const QVector3D& a, const QVector3D& b, const QColor& c) {
  const float r = c.redF(), g = c.greenF(), bl = c.blueF();
  for (const QVector3D& p : {a, b}) {
    const float v[6] = {p.x(), p.y(), p.z(), r, g, bl};
    data_.append(reinterpret_cast<const char*>(v), sizeof v);
  }
}

void LineBatch::end() {
  const auto vertices = static_cast<uint>(data_.size() / static_cast<qsizetype>(sizeof(float) * 6));
  entity_->setEnabled(vertices > 0);
  if (data_ == uploaded_) return;  // an unchanged grid and a path at rest cost no upload
  uploaded_ = data_;
  buffer_->setData(uploaded_);
  position_->setCount(vertices);
  color_->setCount(vertices);
  renderer_->setVertexCount(static_cast<int>(vertices));
}

}  // namespace vgt::gui
