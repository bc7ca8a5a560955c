//! Flag values more than one command reads.

use std::process::ExitCode;

/// `a=true,mode=x` as (name, value) pairs.
pub fn parse_features(s: &str) -> Result<Vec<(String, String)>, ExitCode> {
    s.split(',')
        .filter(|p| !p.trim().is_empty())
        .map(|p| match p.split_once('=') {
            Some((n, v)) => Ok((n.trim().to_string(), v.trim().to_string())),
            None => {
                eprintln!("error: --features `{p}`: write NAME=VALUE (e.g. rim=true)");
                Err(ExitCode::FAILURE)
            }
        })
        .collect()
}
