# bad input for the ctest convex_regions.bad_input.empty_file: no regions
schema: 1
regions: []
