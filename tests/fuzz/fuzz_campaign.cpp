// libFuzzer harness: the campaign TOML reader (apps/src/campaign_config.cpp).
// The text is read as if it were configs/campaigns/fuzz.toml, so the seeds'
// relative paths (templates, scenario sets, robots) resolve.
#include "flctune/apps/campaign_config.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flctune;
  static const std::string kFile = std::string(FLCTUNE_SOURCE_DIR) + "/configs/campaigns/fuzz.toml";
  fuzz::ExpectOnlyParseErrors([&] {
    const apps::CampaignConfig c = apps::ParseCampaign(fuzz::Text(data, size), kFile);
    // What ParseCampaign accepts must write back and read again.
    const std::string resolved = apps::WriteResolvedCampaign(c);
    try {
      apps::ParseCampaign(resolved, kFile);
    } catch (const ParseError& e) {
      fuzz::Finding(std::string("the resolved campaign does not read back: ") + e.what() + "\n" + resolved);
    }
  });
  return 0;
}
