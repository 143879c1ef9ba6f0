csgc_stage(csgc_render . PkgConfig::OIIO TBB::tbb fmt::fmt CLI11::CLI11)
