// GoogleTest main with a QApplication. The platform is fixed per executable (offscreen for the
// widget tests, xcb under xvfb-run for Qt3D) unless QT_QPA_PLATFORM says otherwise.
#include <gtest/gtest.h>

#include <QApplication>
#include <QSettings>
#include <QTemporaryDir>

#include <cstdio>
#include <cstring>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  for (int i = 1; i < argc; ++i)
    if (std::strstr(argv[i], "gtest_list_tests")) return RUN_ALL_TESTS();  // discovery: no display
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", VGT_GUI_PLATFORM);
  QApplication app(argc, argv);
  QApplication::setOrganizationName("vgt-tests");  // never touch the operator's saved layout
  QApplication::setApplicationName("vgt-console-tests");
  // Each test process keeps its settings in a directory of its own. ctest runs the tests as
  // parallel processes. With one shared file, a window closing in one process (which saves its
  // geometry and dock layout) could land between another's QSettings().clear() and its
  // MainWindow restoring the layout. A fresh Debian root once gave a 1451 px window where
  // 1280 was set.
  QTemporaryDir settingsDir;
  if (!settingsDir.isValid()) {
    std::fprintf(stderr, "gui tests: no temporary directory for QSettings: %s\n",
                 qPrintable(settingsDir.errorString()));
    return 2;
  }
  for (const QSettings::Format f : {QSettings::NativeFormat, QSettings::IniFormat})
    QSettings::setPath(f, QSettings::UserScope, settingsDir.path());
  return RUN_ALL_TESTS();
}
