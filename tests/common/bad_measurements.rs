//! The bad measurement files that the API (tests/api/measurement_sets.rs) and the command line
//! (tests/process/capability_cli.rs) must both refuse, naming the place: one table for both.

/// Bad CSV files: (what, file, field, a piece of the rule).
pub const BAD_CSV: &[(&str, &str, &str, &str)] = &[
    ("a non-number (long)", "characteristic,value\nnozzle,0.01\nnozzle,abc\n", "row 3, value", "must be a number (got \"abc\")"),
    ("a non-number (wide)", "part,nozzle,warhead\n1,0.01,0.2\n2,0.02,1.0.1\n", "row 3, warhead", "must be a number"),
    ("NaN (long)", "characteristic,value\nnozzle,0.01\nnozzle,NaN\n", "row 3, value", "finite"),
    ("NaN (wide)", "nozzle,warhead\n0.01,0.2\nnan,0.1\n", "row 3, nozzle", "finite"),
    ("inf (wide)", "nozzle\n0.01\ninf\n", "row 3, nozzle", "finite"),
    ("-inf (long)", "characteristic,value\nnozzle,-inf\nnozzle,0.01\n", "row 2, value", "finite"),
    ("a number out of range (wide)", "nozzle\n0.01\n1e999\n", "row 3, nozzle", "finite"),
    (
        "an unknown characteristic (long cell)",
        "characteristic,value\nnozzle,0.01\nfins,0.02\n",
        "row 3, characteristic",
        "\"fins\" is not a characteristic",
    ),
    ("an unknown characteristic (wide header)", "nozzle,fins\n0.01,0.2\n0.02,0.1\n", "row 1, fins", "\"fins\" is not a characteristic"),
    ("a missing value (empty wide cell)", "nozzle,warhead\n0.01,0.2\n0.02,\n0.03,0.1\n", "row 3, warhead", "is empty"),
    ("fewer than 2 values (long)", "characteristic,value\nnozzle,0.01\n", "row 2, nozzle", "at least 2"),
    ("fewer than 2 values (wide)", "nozzle\n0.01\n", "column nozzle", "at least 2"),
    ("all values equal (long)", "characteristic,value\nnozzle,0.01\nnozzle,0.01\nnozzle,0.01\n", "row 2, nozzle", "the spread is 0"),
    ("all values equal (wide)", "nozzle,warhead\n0.01,0.1\n0.01,0.2\n", "column nozzle", "the spread is 0"),
    (
        "a subgroup of 1 among larger ones (long)",
        "characteristic,value,subgroup\nnozzle,0.01,a\nnozzle,0.02,a\nnozzle,0.03,b\n",
        "row 4, nozzle",
        "subgroup \"b\" of nozzle has 1 value",
    ),
    (
        "a subgroup of 1 among larger ones (wide)",
        "subgroup,nozzle\n1,0.01\n1,0.02\n2,0.03\n2,0.04\n3,0.05\n",
        "row 6, nozzle",
        "subgroup \"3\"",
    ),
    (
        "a unit that disagrees (long unit column)",
        "characteristic,value,unit\nnozzle,0.01,deg\nnozzle,0.02,mm\n",
        "row 3, unit",
        "\"mm\" is not the unit of nozzle (deg)",
    ),
    (
        "a unit that disagrees (wide header)",
        "nozzle [mm],warhead [deg]\n0.01,0.1\n0.02,0.2\n",
        "row 1, nozzle [mm]",
        "\"mm\" is not the unit of nozzle (deg)",
    ),
    (
        "a unit that disagrees (wide header, mass)",
        "warhead_mass [deg]\n0.01\n0.02\n",
        "row 1, warhead_mass [deg]",
        "not the unit of warhead_mass (kg)",
    ),
    (
        "a decimal comma in a comma file (long)",
        "characteristic,value\nnozzle,0,01\nnozzle,0.02\n",
        "row 2",
        "is a comma used as the decimal mark?",
    ),
    ("a decimal comma in a comma file (wide)", "nozzle,warhead\n0.01,0.2\n0.02,0,1\n", "row 3", "is a comma used as the decimal mark?"),
    ("a magnitude below 0", "nozzle:magnitude\n0.01\n-0.02\n", "row 3, nozzle", "≥ 0"),
    ("a magnitude of a scalar characteristic", "warhead_mass:magnitude\n0.1\n0.2\n", "column warhead_mass", "only tilts and offsets"),
];
