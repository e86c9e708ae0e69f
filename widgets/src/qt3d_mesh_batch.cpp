#include "qt3d_mesh_batch.hpp"

#include "qt3d_material.hpp"

#include <Qt3DCore/QAttribute>
#include <Qt3DCore/QBuffer>
#include <Qt3DCore/QEntity>
#include <Qt3DCore/QGeometry>
#include <Qt3DRender/QBlendEquation>
#include <Qt3DRender/QBlendEquationArguments>
#include <Qt3DRender/QCullFace>
#include <Qt3DRender/QDepthTest>
#include <Qt3DRender/QGeometryRenderer>
#include <Qt3DRender/QMaterial>
#include <Qt3DRender/QNoDepthMask>
#include <Qt3DRender/QRenderPass>

#include <cmath>
#include <numbers>

namespace vgt::gui {

namespace {

// A unit shape: positions, normals and triangles, made once; every triangle counter-clockwise
// seen from outside, so that back faces can be culled.
struct UnitShape {
  std::vector<QVector3D> points, normals;
  std::vector<std::uint32_t> triangles;
};

// Radius 1 around y, from y = -0.5 to 0.5; 14 sides look round at the members' size on screen.
const UnitShape& unitCylinder() {
  static const UnitShape shape = [] {
    constexpr int kSides = 14;
    UnitShape s;
    for (int i = 0; i < kSides; ++i) {
      const double t = 2.0 * std::numbers::pi * i / kSides;
      const QVector3D n(static_cast<float>(std::cos(t)), 0.0f, static_cast<float>(std::sin(t)));
      for (float y : {-0.5f, 0.5f}) {
        s.points.push_back(n + QVector3D(0, y, 0));
        s.normals.push_back(n);
      }
    }
    for (std::uint32_t i = 0; i < kSides; ++i) {
      const std::uint32_t a = 2 * i, b = 2 * ((i + 1) % kSides);
      s.triangles.insert(s.triangles.end(), {a, a + 1, b, a + 1, b + 1, b});
    }
    return s;
  }();
  return shape;
}

const UnitShape& unitSphere() {
  static const UnitShape shape = [] {
    constexpr int kRings = 10, kSlices = 16;
    UnitShape s;
    for (int r = 0; r <= kRings; ++r) {
      const double lat = std::numbers::pi * (static_cast<double>(r) / kRings - 0.5);
      for (int k = 0; k <= kSlices; ++k) {
        const double lon = 2.0 * std::numbers::pi * k / kSlices;
        const QVector3D n(static_cast<float>(std::cos(lat) * std::cos(lon)),
                          static_cast<float>(std::cos(lat) * std::sin(lon)),
                          static_cast<float>(std::sin(lat)));
        s.points.push_back(n);
        s.normals.push_back(n);
      }
    }
    for (std::uint32_t r = 0; r < kRings; ++r)
      for (std::uint32_t k = 0; k < kSlices; ++k) {
        const std::uint32_t a = r * (kSlices + 1) + k, b = a + kSlices + 1;
        s.triangles.insert(s.triangles.end(), {a, a + 1, b, a + 1, b + 1, b});
      }
    return s;
  }();
  return shape;
}

// Edge length 1, four corners per face so that each face has its own normal.
const UnitShape& unitBox() {
  static const UnitShape shape = [] {
    UnitShape s;
    for (int axis = 0; axis < 3; ++axis)
      for (float side : {-1.0f, 1.0f}) {
        QVector3D n, u, v;
        n[axis] = side;
        u[(axis + 1) % 3] = 1.0f;
        v[(axis + 2) % 3] = 1.0f;
        const auto base = static_cast<std::uint32_t>(s.points.size());
        for (float a : {-0.5f, 0.5f})
          for (float b : {-0.5f, 0.5f}) {
            s.points.push_back(0.5f * n + a * u + b * v);
            s.normals.push_back(n);
          }
        if (side < 0)
          s.triangles.insert(s.triangles.end(),
                             {base, base + 1, base + 2, base + 2, base + 1, base + 3});
        else
          s.triangles.insert(s.triangles.end(),
                             {base, base + 2, base + 1, base + 2, base + 3, base + 1});
      }
    return s;
  }();
  return shape;
}

void rgbaOf(const QColor& c, float alpha, float out[4]) {
  out[0] = c.redF();
  out[1] = c.greenF();
  out[2] = c.blueF();
  out[3] = alpha;
}

}  // namespace

MeshBatch::MeshBatch(Qt3DCore::QEntity* parent, Qt3DRender::QMaterial* material,
                     Qt3DCore::QComponent* layer) {
  entity_ = new Qt3DCore::QEntity(parent);
  auto* geometry = new Qt3DCore::QGeometry(entity_);
  vertexBuffer_ = new Qt3DCore::QBuffer(geometry);
  indexBuffer_ = new Qt3DCore::QBuffer(geometry);
  const uint stride = sizeof(float) * kFloatsPerVertex;
  position_ =
      new Qt3DCore::QAttribute(vertexBuffer_, Qt3DCore::QAttribute::defaultPositionAttributeName(),
                               Qt3DCore::QAttribute::Float, 3, 0, 0, stride, geometry);
  normal_ = new Qt3DCore::QAttribute(
      vertexBuffer_, Qt3DCore::QAttribute::defaultNormalAttributeName(),
      Qt3DCore::QAttribute::Float, 3, 0, sizeof(float) * 3, stride, geometry);
  color_ = new Qt3DCore::QAttribute(
      vertexBuffer_, Qt3DCore::QAttribute::defaultColorAttributeName(), Qt3DCore::QAttribute::Float,
      4, 0, sizeof(float) * 6, stride, geometry);
  index_ = new Qt3DCore::QAttribute(geometry);
  index_->setAttributeType(Qt3DCore::QAttribute::IndexAttribute);
  index_->setVertexBaseType(Qt3DCore::QAttribute::UnsignedInt);
  index_->setBuffer(indexBuffer_);
  for (auto* a : {position_, normal_, color_, index_}) geometry->addAttribute(a);
  renderer_ = new Qt3DRender::QGeometryRenderer(entity_);
  renderer_->setGeometry(geometry);
  renderer_->setPrimitiveType(Qt3DRender::QGeometryRenderer::Triangles);
  entity_->addComponent(renderer_);
  entity_->addComponent(material);
  entity_->addComponent(layer);
}

void MeshBatch::begin() {
  vertices_.clear();
  indices_.clear();
}

void MeshBatch::vertex(const QVector3D& p, const QVector3D& n, const float rgba[4]) {
  vertices_.insert(vertices_.end(),
                   {p.x(), p.y(), p.z(), n.x(), n.y(), n.z(), rgba[0], rgba[1], rgba[2], rgba[3]});
}

void MeshBatch::addCylinder(const QVector3D& a, const QVector3D& b, float r, const QColor& c,
                            float alpha) {
  const QVector3D d = b - a;
  const float len = d.length();
  if (len < 1e-6f) return;
  // The unit cylinder's y onto the member's axis, x and z onto two directions across it.
  const QVector3D axis = d / len;
  const QVector3D helper = std::abs(axis.z()) < 0.9f ? QVector3D(0, 0, 1) : QVector3D(1, 0, 0);
  const QVector3D u = QVector3D::crossProduct(axis, helper).normalized();
  const QVector3D v = QVector3D::crossProduct(u, axis);
  const QVector3D mid = 0.5f * (a + b);
  float rgba[4];
  rgbaOf(c, alpha, rgba);
  const UnitShape& s = unitCylinder();
  const auto base = static_cast<std::uint32_t>(vertexCount());
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const QVector3D& p = s.points[i];
    const QVector3D n = s.normals[i].x() * u + s.normals[i].z() * v;
    vertex(mid + r * p.x() * u + len * p.y() * axis + r * p.z() * v, n, rgba);
  }
  for (std::uint32_t t : s.triangles) indices_.push_back(base + t);
}

void MeshBatch::addSphere(const QVector3D& centre, float r, const QColor& c, float alpha) {
  float rgba[4];
  rgbaOf(c, alpha, rgba);
  const UnitShape& s = unitSphere();
  const auto base = static_cast<std::uint32_t>(vertexCount());
  for (const QVector3D& n : s.points) vertex(centre + r * n, n, rgba);
  for (std::uint32_t t : s.triangles) indices_.push_back(base + t);
}

void MeshBatch::addBox(const QVector3D& centre, const QVector3D& size, const QQuaternion& rotation,
                       const QColor& c, float alpha) {
  float rgba[4];
  rgbaOf(c, alpha, rgba);
  const UnitShape& s = unitBox();
  const auto base = static_cast<std::uint32_t>(vertexCount());
  for (std::size_t i = 0; i < s.points.size(); ++i)
    vertex(centre + rotation.rotatedVector(s.points[i] * size),
           rotation.rotatedVector(s.normals[i]), rgba);
  for (std::uint32_t t : s.triangles) indices_.push_back(base + t);
}

void MeshBatch::end() {
  entity_->setEnabled(!indices_.empty());
  const QByteArray v(reinterpret_cast<const char*>(vertices_.data()),
                     static_cast<qsizetype>(vertices_.size() * sizeof(float)));
  const QByteArray i(reinterpret_cast<const char*>(indices_.data()),
                     static_cast<qsizetype>(indices_.size() * sizeof(std::uint32_t)));
  // A truss at rest costs no upload.
  if (v == uploadedVertices_ && i == uploadedIndices_) return;
  uploadedVertices_ = v;
  uploadedIndices_ = i;
  vertexBuffer_->setData(uploadedVertices_);
  indexBuffer_->setData(uploadedIndices_);
  const auto n = static_cast<uint>(vertexCount());
  for (auto* a : {position_, normal_, color_}) a->setCount(n);
  index_->setCount(static_cast<uint>(indices_.size()));
  renderer_->setVertexCount(static_cast<int>(indices_.size()));
}

Qt3DRender::QMaterial* litVertexColorMaterial(Qt3DCore::QEntity* parent,
                                              const QByteArray& vertexShader,
                                              const QByteArray& fragmentShader, bool translucent) {
  const ShaderMaterial m = shaderMaterial(parent, vertexShader, fragmentShader);
  Qt3DRender::QRenderPass* pass = m.pass;
  // Back faces culled: llvmpipe's time goes into pixels, and a translucent shape then blends
  // its near side only, once, instead of its far side under it.
  auto* cull = new Qt3DRender::QCullFace(pass);
  cull->setMode(Qt3DRender::QCullFace::Back);
  pass->addRenderState(cull);
  auto* depth = new Qt3DRender::QDepthTest(pass);
  depth->setDepthFunction(Qt3DRender::QDepthTest::LessOrEqual);
  pass->addRenderState(depth);
  if (translucent) {
    auto* equation = new Qt3DRender::QBlendEquation(pass);
    equation->setBlendFunction(Qt3DRender::QBlendEquation::Add);
    auto* arguments = new Qt3DRender::QBlendEquationArguments(pass);
    arguments->setSourceRgb(Qt3DRender::QBlendEquationArguments::SourceAlpha);
    arguments->setDestinationRgb(Qt3DRender::QBlendEquationArguments::OneMinusSourceAlpha);
    arguments->setSourceAlpha(Qt3DRender::QBlendEquationArguments::One);
    arguments->setDestinationAlpha(Qt3DRender::QBlendEquationArguments::OneMinusSourceAlpha);
    pass->addRenderState(equation);
    pass->addRenderState(arguments);
    pass->addRenderState(new Qt3DRender::QNoDepthMask(pass));
  }
  return m.material;
}

}  // namespace vgt::gui
