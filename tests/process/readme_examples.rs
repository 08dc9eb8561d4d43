//! The README's command-line examples with a shown output, run against the built binary: each one
//! marked `<!-- readme-example: NAME -->` before its fenced block is run as written (its `$ ` line
//! and the `\` lines continuing it), and every figure on the lines the README shows must be the
//! figure printed, to the precision the README prints it. So a change of the model or of the
//! output that the README does not follow fails here, with the line.
//!
//! A shown line is found in the output by its words (the line with every number taken out), in
//! order; a line that ends with `…` or `...` is matched on what comes before it, and a line that is
//! only `...` stands for lines left out.

use std::process::Command;

const README: &str = include_str!("../../README.md");

/// The marked examples this file runs; every marker in the README must be one of them, so an
/// example cannot be marked and silently left unchecked.
const EXAMPLES: [&str; 5] =
    ["trajectory-three-fin", "optimize-cost-table", "capability-nozzle", "optimize-sheet", "calibrate-firing-table"];

/// One marked example: the command's arguments (after the program) and the lines shown as its output.
struct Example {
    args: Vec<String>,
    shown: Vec<String>,
}

/// The fenced block after `<!-- readme-example: NAME -->`.
fn example(name: &str) -> Example {
    let marker = format!("<!-- readme-example: {name} -->");
    let at = README.find(&marker).unwrap_or_else(|| panic!("the README has no {marker}"));
    let mut lines = README[at + marker.len()..].lines().skip_while(|l| l.trim().is_empty());
    let fence = lines.next().unwrap_or_default();
    assert!(fence.starts_with("```"), "{marker} is not followed by a fenced block (found {fence:?})");
    let block: Vec<&str> = lines.take_while(|l| !l.starts_with("```")).collect();
    let first = block.first().and_then(|l| l.strip_prefix("$ ")).unwrap_or_else(|| panic!("{name}: the block does not start with `$ `"));
    let mut command = String::new();
    let mut rest = block[1..].iter();
    let mut line = first;
    loop {
        match line.trim_end().strip_suffix('\\') {
            Some(part) => {
                command.push_str(part);
                command.push(' ');
                line = rest.next().unwrap_or_else(|| panic!("{name}: the command's last line ends with \\"));
            }
            None => {
                command.push_str(line);
                break;
            }
        }
    }
    let words = shell_words(&command);
    let args = match words.iter().map(String::as_str).collect::<Vec<_>>().as_slice() {
        ["tolplan", ..] => words[1..].to_vec(),
        ["cargo", "run", "--release", "--", ..] => words[4..].to_vec(),
        _ => panic!("{name}: the command {command:?} is neither `tolplan …` nor `cargo run --release -- …`"),
    };
    Example { args, shown: rest.map(|l| l.to_string()).collect() }
}

/// Splits a command line as a shell does for the README's forms: blanks separate words, and single
/// or double quotes keep their content in one word.
fn shell_words(line: &str) -> Vec<String> {
    let (mut words, mut word, mut quote, mut in_word) = (Vec::new(), String::new(), None, false);
    for c in line.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => word.push(c),
            (None, '\'' | '"') => {
                quote = Some(c);
                in_word = true;
            }
            (None, c) if c.is_whitespace() => {
                if in_word {
                    words.push(std::mem::take(&mut word));
                    in_word = false;
                }
            }
            (None, c) => {
                word.push(c);
                in_word = true;
            }
        }
    }
    assert!(quote.is_none(), "an unclosed quote in {line:?}");
    if in_word {
        words.push(word);
    }
    words
}

/// A line's numbers as written (with their sign, decimals and exponent), and the line with each
/// one replaced by `#`.
fn figures(line: &str) -> (Vec<&str>, String) {
    let b = line.as_bytes();
    let (mut numbers, mut skeleton, mut i) = (Vec::new(), String::new(), 0);
    while i < b.len() {
        let sign = b[i] == b'-' && i + 1 < b.len() && b[i + 1].is_ascii_digit() && (i == 0 || !b[i - 1].is_ascii_alphanumeric());
        if b[i].is_ascii_digit() || sign {
            let start = i;
            i += 1;
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
            if i + 1 < b.len() && b[i] == b'.' && b[i + 1].is_ascii_digit() {
                i += 1;
                while i < b.len() && b[i].is_ascii_digit() {
                    i += 1;
                }
            }
            if i + 1 < b.len()
                && b[i] == b'e'
                && (b[i + 1].is_ascii_digit() || (b[i + 1] == b'-' && i + 2 < b.len() && b[i + 2].is_ascii_digit()))
            {
                i += 2;
                while i < b.len() && b[i].is_ascii_digit() {
                    i += 1;
                }
            }
            numbers.push(&line[start..i]);
            skeleton.push('#');
        } else {
            let c = line[i..].chars().next().unwrap();
            skeleton.push(c);
            i += c.len_utf8();
        }
    }
    (numbers, skeleton.split_whitespace().collect::<Vec<_>>().join(" "))
}

/// Whether `printed` rounds to `shown` at the decimals `shown` is written with.
fn same_figure(shown: &str, printed: &str) -> bool {
    if shown == printed {
        return true;
    }
    let (Ok(s), Ok(p)) = (shown.parse::<f64>(), printed.parse::<f64>()) else { return false };
    let mantissa = shown.split('e').next().unwrap();
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len());
    let exponent: i32 = shown.split_once('e').map_or(0, |(_, e)| e.parse().unwrap_or(0));
    (p - s).abs() <= 0.5 * 10f64.powi(exponent - decimals as i32) * (1.0 + 1e-9)
}

/// Runs the example and holds every figure of every shown line to the output.
fn check(name: &str) {
    let ex = example(name);
    let out = Command::new(env!("CARGO_BIN_EXE_tolplan"))
        .args(&ex.args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the binary runs");
    assert!(out.status.success(), "{name}: {:?} failed: {}", ex.args, String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let printed: Vec<&str> = stdout.lines().collect();
    let mut from = 0;
    let mut compared = 0;
    for shown in ex.shown.iter().map(|l| l.trim_end()).filter(|l| !l.trim().is_empty()) {
        if matches!(shown.trim(), "..." | "…") {
            continue;
        }
        let (cut, truncated) = match shown.strip_suffix('…').or_else(|| shown.strip_suffix("...")) {
            Some(head) => (head.trim_end(), true),
            None => (shown, false),
        };
        let (want, skeleton) = figures(cut);
        let found = printed[from..].iter().position(|p| {
            let (_, s) = figures(p);
            if truncated { s.starts_with(&skeleton) } else { s == skeleton }
        });
        let Some(k) = found else {
            panic!("{name}: the README's line\n  {shown}\nis not in the output (after line {from}):\n{stdout}");
        };
        let line = printed[from + k];
        let (got, _) = figures(line);
        for (w, g) in want.iter().zip(&got) {
            assert!(same_figure(w, g), "{name}: the README shows {w} where the program prints {g}:\n  README: {shown}\n  output: {line}");
            compared += 1;
        }
        from += k + 1;
    }
    assert!(compared > 0, "{name}: no figure compared");
}

#[test]
fn every_marked_example_is_checked_here() {
    let marked: Vec<&str> =
        README.match_indices("<!-- readme-example: ").map(|(i, m)| README[i + m.len()..].split(" -->").next().unwrap()).collect();
    for m in &marked {
        assert!(EXAMPLES.contains(m), "the README marks {m:?}, which readme_examples.rs does not run");
    }
    for e in EXAMPLES {
        assert!(marked.contains(&e), "the README no longer marks {e:?}");
    }
}

#[test]
fn the_figures_are_held_to_their_printed_precision() {
    assert!(same_figure("13605.40", "13605.4012"));
    assert!(!same_figure("13605.40", "13605.41"));
    assert!(same_figure("0.0e0", "0.0e0"));
    assert!(!same_figure("76.3", "76.4"));
    let (n, s) = figures("  cost 135.00 EUR   predicted area 59599 m² [95 % CI 59590, 59608]");
    assert_eq!(n, ["135.00", "59599", "95", "59590", "59608"]);
    assert_eq!(s, "cost # EUR predicted area # m² [# % CI #, #]");
    assert_eq!(figures("LSL -0.1146 at 13.7km fin-3").0, ["-0.1146", "13.7", "3"]);
    assert_eq!(
        shell_words("optimize --require 'pe_range<=0.0055R'  --x \"a b\""),
        ["optimize", "--require", "pe_range<=0.0055R", "--x", "a b"]
    );
}

#[test]
fn trajectory_three_fin() {
    check("trajectory-three-fin");
}

#[test]
fn optimize_cost_table() {
    check("optimize-cost-table");
}

#[test]
fn capability_nozzle() {
    check("capability-nozzle");
}

#[test]
fn optimize_sheet() {
    check("optimize-sheet");
}

#[test]
fn calibrate_firing_table() {
    check("calibrate-firing-table");
}
