// vgt-console: the operator console. See docs/user-guide.md.
#include "console_app.hpp"

#include "vgt/version.hpp"

#include <QApplication>

#include <cstdio>
#include <string_view>

int main(int argc, char** argv) {
  // --version needs no display.
  for (int i = 1; i < argc; ++i)
    if (std::string_view(argv[i]) == "--version") {
      std::printf("vgt-console %s\n", vgt::kVersion);
      return 0;
    }
  QApplication app(argc, argv);
  QApplication::setOrganizationName("vgt");
  QApplication::setApplicationName("vgt-console");
  QApplication::setApplicationVersion(vgt::kVersion);
  vgt::gui::StartOptions options;
  QString error;
  if (!vgt::gui::parseStartOptions(QApplication::arguments(), options, &error)) {
    std::fprintf(stderr, "%s\n", error.toLocal8Bit().constData());
    return error.startsWith("Usage") ? 0 : 2;
  }
  if (options.version) {
    std::printf("vgt-console %s\n", vgt::kVersion);
    return 0;
  }
  if (!options.selfTest.isEmpty()) return vgt::gui::runSelfTest(options);
  return vgt::gui::runConsole(options);
}
