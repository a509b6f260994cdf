//! Rewrites the generated example missions in `missions/` (see `mission::generate`).
//! With `--wide N`, prints the coverage mission of N areas in a 3 km world instead.

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let [flag, n] = args.as_slice()
        && flag == "--wide"
    {
        match n.parse::<usize>() {
            Ok(n) if (1..=64).contains(&n) => {
                print!("{}", auvplan::mission::generate::wide_coverage_mission(n));
                return;
            }
            _ => {
                eprintln!("--wide takes an area count 1..=64, got `{n}`");
                std::process::exit(2);
            }
        }
    }
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions");
    for (name, text) in auvplan::mission::generate::generated_missions() {
        let path = dir.join(&name);
        if let Err(e) = std::fs::write(&path, text) {
            eprintln!("{}: {e}", path.display());
            std::process::exit(2);
        }
        println!("wrote {}", path.display());
    }
}
