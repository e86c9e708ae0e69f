#pragma once
// Shared helpers of the GUI tests: image comparison against goldens, colour detection, and the
// two reference states of the screenshots (the paper's Sec. 4.1 start and the end of its
// Fig. 9 +z jog).

#include "vgt/manipulator.hpp"
#include "vgt/widgets/camera_rig.hpp"
#include "vgt/widgets/console_model.hpp"
#include "vgt/widgets/truss_scene.hpp"

#include <QColor>
#include <QImage>
#include <QPoint>
#include <QPointF>
#include <QString>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace vgt::gui {
class RuntimeConsole;
}

namespace vgt::gui::test {

std::shared_ptr<const Manipulator> sers();

struct ImageDiff {
  bool sameSize = false;
  double meanAbs = 0.0;       // mean absolute channel difference, 0..255
  double fractionOver = 1.0;  // fraction of pixels with a channel off by more than the threshold
};
ImageDiff compareImages(const QImage& a, const QImage& b, int threshold = 48);

// Save `image` to the artifacts directory as <name>.png and compare it with goldens/<name>.png.
// With VGT_UPDATE_GOLDENS=1 the golden is (re)written instead. Returns an empty string when it
// matches, else the reason.
std::string checkGolden(const QImage& image, const QString& name, double maxFractionOver = 0.02,
                        double maxMeanAbs = 6.0);
QString artifactPath(const QString& name);

// Pixels within `tolerance` (per channel) of `color`, and their centroid.
int countColor(const QImage& image, const QColor& color, int tolerance = 40);
std::optional<QPointF> centroidOf(const QImage& image, const QColor& color, int tolerance = 40);
// Pixels whose hue is near that of `color` and that are saturated (shading-proof).
int countHue(const QImage& image, const QColor& color, int hueTolerance = 14,
             int minSaturation = 120, int minValue = 60);

// A console on the real runtime with the simulated backend, in virtual time (nothing moves
// until advance()), connected. Null (with an ADD_FAILURE) if it does not connect.
std::unique_ptr<RuntimeConsole> virtualConsole(std::shared_ptr<const Manipulator> m = sers());

// The state a view is shown at rest at these joints: commanded = measured = `real`, {P} from
// the exact chain (what the scene and the readouts expect of a snapshot).
ConsoleState restingState(const Manipulator& m, const JointVector& phi, const JointVector& real);

// The Sec. 4.1 start (the runtime's first snapshot: Phi by module FK of the measured start
// lengths), and the end of the Fig. 9 jog: B(vz) = 6.5 in/s with the paper's settings
// (Table 1 model, undamped pseudoinverse, no drift correction, stop at the first limit) in the
// core's resolved-rate controller, dt 0.01 s, until the first real limit.
ConsoleState startState();
ConsoleState fig9EndState(std::vector<Eigen::Vector3d>* path = nullptr, double* tEnd = nullptr,
                          std::string* stopLabel = nullptr);

// A TCP port on the loopback that nobody listens on (a private virtualcan bus).
int freePort();

}  // namespace vgt::gui::test

namespace vgt::gui::test {

// A translucent sphere (alpha 0.4) in front of an opaque member, seen from the top: the scene
// with it, with the sphere opaque and without it, the camera, and two pixels to probe: one
// where the sphere covers the member and one where it covers only the background.
struct TranslucencyCase {
  SceneContent glass, opaque, memberOnly;
  CameraRig rig;
  QPoint overMember, overBackground;
  float alpha = 0.4f;
};
TranslucencyCase translucencyCase(int width, int height);
// Over the background the translucent pixel is alpha * opaque + (1 - alpha) * background, and
// over the member alpha * opaque + (1 - alpha) * member: the sphere is blended once, after the
// member (which its missing depth writes do not hide), whatever the order of the scene's lists.
void expectBlended(const TranslucencyCase& c, const QImage& glass, const QImage& opaque,
                   const QImage& memberOnly, int tolerance);

}  // namespace vgt::gui::test
