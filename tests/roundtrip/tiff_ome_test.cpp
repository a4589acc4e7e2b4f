// OME-TIFF: the <Pixels> element of the first page's OME-XML maps the pages
// onto z, channels and time in any DimensionOrder, and gives the physical
// pixel size and time step in their units. Files written here with libtiff.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "formats/tiff/tiff_ome.h"
#include "test_support.h"
#include "tiff_test_util.h"
#include "volio/io.h"

namespace {

using volio::test::TempDir;
using volio::tiff::parse_ome;

// The sample of pixel (x, y) of the plane at (z, c, t): unique per plane.
std::uint8_t value(std::uint32_t x, std::uint32_t y, std::uint64_t z, std::uint64_t c, std::uint64_t t) {
    return static_cast<std::uint8_t>(x + 4 * y + 16 * z + 64 * c + 128 * t);
}

std::string ome_xml(const std::string& pixels_attributes, const std::string& inner = "") {
    return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
           "<OME xmlns=\"http://www.openmicroscopy.org/Schemas/OME/2016-06\">"
           "<Image ID=\"Image:0\" Name=\"a &amp; b\"><Pixels ID=\"Pixels:0\" " +
           pixels_attributes + ">" + inner + "</Pixels></Image></OME>";
}

// Pages in `order` (fastest of Z, C, T first), 4x3 pixels, description on page 1.
void write_ome(const std::string& path, const std::string& order, std::uint64_t nz, std::uint64_t nc, std::uint64_t nt,
               const std::string& xml) {
    const std::uint64_t n[3] = {nz, nc, nt};
    std::uint64_t strides[3], stride = 1;
    for (int i = 0; i < 3; ++i) {
        const char a = order[2 + i];
        const int axis = a == 'Z' ? 0 : a == 'C' ? 1 : 2;
        strides[axis] = stride;
        stride *= n[axis];
    }
    std::vector<volio::test::tiff::PageSpec> pages;
    for (std::uint64_t page = 0; page < nz * nc * nt; ++page) {
        const std::uint64_t z = page / strides[0] % nz, c = page / strides[1] % nc, t = page / strides[2] % nt;
        volio::test::tiff::PageSpec p;
        p.width = 4;
        p.height = 3;
        if (page == 0) p.description = xml;
        for (std::uint32_t y = 0; y < 3; ++y)
            for (std::uint32_t x = 0; x < 4; ++x) p.samples.push_back(std::byte{value(x, y, z, c, t)});
        pages.push_back(std::move(p));
    }
    ASSERT_EQ(volio::test::tiff::write_tiff(path, pages), "");
}

TEST(TiffOme, EveryDimensionOrderMapsPagesOntoZChannelsAndTime) {
    for (const char* order : {"XYZCT", "XYZTC", "XYCZT", "XYCTZ", "XYTZC", "XYTCZ"}) {
        SCOPED_TRACE(order);
        TempDir tmp;
        const std::string f = (tmp / "a.ome.tif").string();
        write_ome(f, order, 3, 2, 2,
                  ome_xml(std::string("DimensionOrder=\"") + order +
                          "\" Type=\"uint8\" SizeX=\"4\" SizeY=\"3\" SizeZ=\"3\" SizeC=\"2\" SizeT=\"2\""));
        auto v = volio::read(f);
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        ASSERT_EQ(v->spec.dims, (std::array<std::uint64_t, 3>{4, 3, 3}));
        ASSERT_EQ(v->spec.channel_count(), 2u);
        ASSERT_EQ(v->spec.frames, 2u);
        std::size_t wrong = 0;
        for (std::uint64_t t = 0; t < 2; ++t)
            for (std::uint64_t z = 0; z < 3; ++z)
                for (std::uint32_t y = 0; y < 3; ++y)
                    for (std::uint32_t x = 0; x < 4; ++x)
                        for (std::uint64_t c = 0; c < 2; ++c)
                            wrong += v->samples<std::uint8_t>(t)[((z * 3 + y) * 4 + x) * 2 + c] != value(x, y, z, c, t);
        EXPECT_EQ(wrong, 0u);
    }
}

TEST(TiffOme, PhysicalSizesInTheirUnitsAndTheTimeStep) {
    TempDir tmp;
    const std::string f = (tmp / "s.ome.tif").string();
    write_ome(f, "XYZCT", 2, 1, 3,
              ome_xml("DimensionOrder=\"XYZCT\" Type=\"uint8\" SizeX=\"4\" SizeY=\"3\" SizeZ=\"2\" SizeC=\"1\" "
                      "SizeT=\"3\" PhysicalSizeX=\"0.325\" PhysicalSizeXUnit=\"\u00b5m\" PhysicalSizeY=\"325\" "
                      "PhysicalSizeYUnit=\"nm\" PhysicalSizeZ='1.5' TimeIncrement=\"150\" TimeIncrementUnit=\"ms\""));
    auto v = volio::read(f);
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    EXPECT_DOUBLE_EQ(v->spec.spacing[0], 0.325);
    EXPECT_DOUBLE_EQ(v->spec.spacing[1], 0.325);
    EXPECT_DOUBLE_EQ(v->spec.spacing[2], 1.5);
    EXPECT_DOUBLE_EQ(v->spec.frame_duration, 0.15);
    EXPECT_EQ(v->spec.frames, 3u);
    bool unit = false, order = false;
    for (const auto& [k, val] : v->spec.metadata) {
        unit |= k == "unit" && val == "micron";
        order |= k == "ome.dimension_order" && val == "XYZCT";
    }
    EXPECT_TRUE(unit);
    EXPECT_TRUE(order);
}

TEST(TiffOme, SizesThatDoNotMatchThePagesAreANoteNotAGuess) {
    TempDir tmp;
    const std::string f = (tmp / "m.ome.tif").string();
    // 6 pages, but the document claims 4 x 3 x 5 planes: read as 6 slices, with a note.
    write_ome(f, "XYZCT", 6, 1, 1,
              ome_xml("DimensionOrder=\"XYZCT\" Type=\"uint8\" SizeX=\"4\" SizeY=\"3\" SizeZ=\"4\" SizeC=\"3\" SizeT=\"5\""));
    auto ov = volio::open(f);
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->spec.dims[2], 6u);
    EXPECT_EQ(ov->spec.frames, 1u);
    bool noted = false;
    for (const auto& n : ov->reader->notes()) noted |= n.code == "ome-shape";
    EXPECT_TRUE(noted);
}

TEST(TiffOme, ParserTakesOnlyAUsablePixelsElement) {
    EXPECT_FALSE(parse_ome("ImageJ=1.54f\nimages=3\n"));
    EXPECT_FALSE(parse_ome("<OME><Image><Pixels SizeX=\"4\" SizeY=\"3\"/></Image></OME>"));  // no order
    EXPECT_FALSE(parse_ome(ome_xml("DimensionOrder=\"XYQCT\" SizeX=\"4\" SizeY=\"3\"")));
    EXPECT_FALSE(parse_ome(ome_xml("DimensionOrder=\"XYZCT\" SizeX=\"4\" SizeY=\"0\"")));
    EXPECT_FALSE(parse_ome(ome_xml("DimensionOrder=\"XYZCT\" SizeX=\"4\" SizeY=\"3\" SizeZ=\"-2\"")));
    EXPECT_FALSE(parse_ome(ome_xml("DimensionOrder=\"XYZCT\" SizeX=\"4\" SizeY=\"3\" SizeZ=\"99999999999\"")));
    EXPECT_FALSE(parse_ome(ome_xml("DimensionOrder=\"XYZCT SizeX=\"4\"")));  // unterminated
    // A prefixed element, single quotes, an entity, an unknown unit (size left unset).
    auto p = parse_ome("<ome:OME xmlns:ome=\"x\"><ome:Pixels DimensionOrder='XYCZT' SizeX='4' SizeY='3' SizeC='2' "
                       "PhysicalSizeX='2' PhysicalSizeXUnit='&#181;m' PhysicalSizeY='2' PhysicalSizeYUnit='parsec'>"
                       "</ome:Pixels></ome:OME>");
    ASSERT_TRUE(p);
    EXPECT_EQ(p->order, "XYCZT");
    EXPECT_EQ(p->size_c, 2u);
    EXPECT_EQ(p->size_z, 1u);
    ASSERT_TRUE(p->um_x);
    EXPECT_EQ(*p->um_x, 2.0);
    EXPECT_FALSE(p->um_y);
    // Planes in two files.
    auto m = parse_ome(ome_xml("DimensionOrder=\"XYZCT\" SizeX=\"4\" SizeY=\"3\" SizeZ=\"2\"",
                               "<TiffData IFD=\"0\"><UUID FileName=\"a.ome.tif\">urn:uuid:1</UUID></TiffData>"
                               "<TiffData IFD=\"0\" FirstZ=\"1\"><UUID FileName=\"b.ome.tif\">urn:uuid:2</UUID></TiffData>"));
    ASSERT_TRUE(m);
    EXPECT_TRUE(m->multi_file);
}

}  // namespace
