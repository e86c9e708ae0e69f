#include "qt3d_material.hpp"

#include <Qt3DRender/QEffect>
#include <Qt3DRender/QGraphicsApiFilter>
#include <Qt3DRender/QMaterial>
#include <Qt3DRender/QRenderPass>
#include <Qt3DRender/QShaderProgram>
#include <Qt3DRender/QTechnique>

namespace vgt::gui {

ShaderMaterial shaderMaterial(Qt3DCore::QNode* parent, const QByteArray& vertexShader,
                              const QByteArray& fragmentShader) {
  auto* material = new Qt3DRender::QMaterial(parent);
  auto* effect = new Qt3DRender::QEffect(material);
  auto* technique = new Qt3DRender::QTechnique(effect);
  technique->graphicsApiFilter()->setApi(Qt3DRender::QGraphicsApiFilter::OpenGL);
  technique->graphicsApiFilter()->setProfile(Qt3DRender::QGraphicsApiFilter::CoreProfile);
  technique->graphicsApiFilter()->setMajorVersion(3);
  technique->graphicsApiFilter()->setMinorVersion(2);
  auto* pass = new Qt3DRender::QRenderPass(technique);
  auto* program = new Qt3DRender::QShaderProgram(pass);
  program->setVertexShaderCode(vertexShader);
  program->setFragmentShaderCode(fragmentShader);
  pass->setShaderProgram(program);
  technique->addRenderPass(pass);
  effect->addTechnique(technique);
  material->setEffect(effect);
  return {material, pass};
}

}  // namespace vgt::gui
