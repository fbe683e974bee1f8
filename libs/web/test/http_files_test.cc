// ServeFile (http_files.h) on a folder of its own: files with their Content-Type, index.html for
// "/" and folders, 404 for what is missing, and every traversal refused before the file system.
#include "tentacle/web/http_files.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace tentacle::web {
namespace {

namespace fs = std::filesystem;

class HttpFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(root_ + "/assets/js");
    Write(root_ + "/assets/index.html", "<h1>tentacle</h1>");
    Write(root_ + "/assets/js/index.html", "js index");
    Write(root_ + "/assets/js/app.js", "let x = 1;");
    Write(root_ + "/assets/a b.css", "b{}");
    Write(root_ + "/secret.txt", "secret");
  }
  void TearDown() override { fs::remove_all(root_); }
  static void Write(const std::string& path, const std::string& text) {
    std::ofstream(path) << text;
  }
  std::string Header(const HttpReply& reply, const std::string& name) {
    for (const auto& [n, v] : reply.headers) {
      if (n == name) return v;
    }
    return "";
  }
  const std::string root_ = ::testing::TempDir() + "/http_files_" + std::to_string(getpid());
  const std::string assets_ = root_ + "/assets";
};

TEST_F(HttpFiles, ServesFilesWithTheirType) {
  const HttpReply index = ServeFile(assets_, "GET", "/");
  EXPECT_EQ(index.status, 200);
  EXPECT_EQ(index.body, "<h1>tentacle</h1>");
  EXPECT_EQ(Header(index, "Content-Type"), "text/html; charset=utf-8");
  const HttpReply js = ServeFile(assets_, "GET", "/js/app.js?v=3");
  EXPECT_EQ(js.status, 200);
  EXPECT_EQ(js.body, "let x = 1;");
  EXPECT_EQ(Header(js, "Content-Type"), "text/javascript; charset=utf-8");
  EXPECT_EQ(ServeFile(assets_, "GET", "/js").body, "js index");
  EXPECT_EQ(ServeFile(assets_, "GET", "/a%20b.css").body, "b{}");
  EXPECT_EQ(Header(ServeFile(assets_, "GET", "/a%20b.css"), "Content-Type"),
            "text/css; charset=utf-8");
  const HttpReply head = ServeFile(assets_, "HEAD", "/js/app.js");
  EXPECT_EQ(head.status, 200);
  EXPECT_TRUE(head.body.empty());
}

TEST_F(HttpFiles, MissingIs404AndOtherMethods405) {
  EXPECT_EQ(ServeFile(assets_, "GET", "/nope.html").status, 404);
  EXPECT_EQ(ServeFile(assets_, "GET", "").status, 404);
  EXPECT_EQ(ServeFile("", "GET", "/").status, 404);
  EXPECT_EQ(ServeFile(assets_, "POST", "/").status, 405);
  EXPECT_EQ(ServeFile(assets_, "PUT", "/index.html").status, 405);
}

TEST_F(HttpFiles, RefusesTraversal) {
  ASSERT_TRUE(fs::exists(assets_ + "/../secret.txt"));
  for (const char* target :
       {"/../secret.txt", "/js/../../secret.txt", "/%2e%2e/secret.txt", "/%2E%2E%2Fsecret.txt",
        "/..%2fsecret.txt", "/..\\secret.txt", "/%5c..%5csecret.txt", "/index.html%00.js", "/%zz",
        "/%2", "//../secret.txt"}) {
    const HttpReply reply = ServeFile(assets_, "GET", target);
    EXPECT_EQ(reply.status, 404) << target;
    EXPECT_EQ(reply.body.find("secret"), std::string::npos) << target;
  }
}

TEST(ContentType, ByExtension) {
  EXPECT_EQ(ContentTypeOf("x.json"), "application/json");
  EXPECT_EQ(ContentTypeOf("uPlot.min.css"), "text/css; charset=utf-8");
  EXPECT_EQ(ContentTypeOf("x.svg"), "image/svg+xml");
  EXPECT_EQ(ContentTypeOf("Makefile"), "application/octet-stream");
}

}  // namespace
}  // namespace tentacle::web
