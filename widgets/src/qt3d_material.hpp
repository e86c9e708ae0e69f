#pragma once
// A Qt3D material that runs the view's own shaders: one OpenGL 3.2 core technique with one
// pass, whose render states the caller adds (line width, culling, blending).

#include <QByteArray>

namespace Qt3DCore {
class QNode;
}  // namespace Qt3DCore
namespace Qt3DRender {
class QMaterial;
class QRenderPass;
}  // namespace Qt3DRender

namespace vgt::gui {

struct ShaderMaterial {
  Qt3DRender::QMaterial* material = nullptr;
  Qt3DRender::QRenderPass* pass = nullptr;
};

// The shaders are GLSL 1.50 core sources (widgets/resources/shaders).
ShaderMaterial shaderMaterial(Qt3DCore::QNode* parent, const QByteArray& vertexShader,
                              const QByteArray& fragmentShader);

}  // namespace vgt::gui
