//! Q variables by name, stored and derived (PLOT3D User's Manual, NASA TM-101067, §3 and
//! App. B: Q = (ρ, ρu, ρv, ρw, e₀), non-dimensional, e₀ the total energy per unit volume).
//!
//! | name | formula |
//! |---|---|
//! | `density` | ρ = Q₁ |
//! | `momentum-x`, `momentum-y`, `momentum-z` | ρu = Q₂, ρv = Q₃, ρw = Q₄ (no ρw in 2-D) |
//! | `energy` | e₀ = Q₅ (Q₄ in 2-D) |
//! | `speed` | \|V\| = √((ρu)² + (ρv)² + (ρw)²) / ρ |
//! | `pressure` | p = (γ − 1)(e₀ − ½ ρ\|V\|²) (perfect gas; γ = `--gamma`, default 1.4) |
//! | `mach` | M = \|V\| / c with c = √(γ p / ρ) |
//!
//! Derived variables are undefined where ρ ≤ 0 (and `mach` where p ≤ 0): such a node is an
//! error naming it, not a silent NaN.

use super::{Plot3dError, SolutionBlock};

/// Ratio of specific heats of air, the default γ.
pub const DEFAULT_GAMMA: f64 = 1.4;

/// Every name [`q_variable`] knows.
pub const Q_VARIABLES: [&str; 8] = [
    "density",
    "momentum-x",
    "momentum-y",
    "momentum-z",
    "energy",
    "speed",
    "pressure",
    "mach",
];

/// The named Q variable of a block, one value per node (module docs for the formulas).
pub fn q_variable(block: &SolutionBlock, name: &str, gamma: f64) -> Result<Vec<f64>, Plot3dError> {
    let three_d = block.q.len() == 5;
    let energy = block.q.len() - 1;
    let stored = match name {
        "density" => Some(0),
        "momentum-x" => Some(1),
        "momentum-y" => Some(2),
        "momentum-z" if three_d => Some(3),
        "momentum-z" => {
            return Err(Plot3dError::Variable(
                "momentum-z: a 2-D solution has no ρw".into(),
            ));
        }
        "energy" => Some(energy),
        "speed" | "pressure" | "mach" => None,
        other => {
            return Err(Plot3dError::Variable(format!(
                "unknown Q variable {other:?}; use one of {}",
                Q_VARIABLES.join(", ")
            )));
        }
    };
    if let Some(index) = stored {
        return Ok(block.q[index].clone());
    }
    if !(gamma.is_finite() && gamma > 1.0) {
        return Err(Plot3dError::Variable(format!(
            "--gamma {gamma}: γ must be a finite number above 1"
        )));
    }
    let n = block.q[0].len();
    let mut out = Vec::with_capacity(n);
    for node in 0..n {
        let rho = block.q[0][node];
        if rho.is_nan() || rho <= 0.0 {
            return Err(undefined(block, node, name, format!("density ρ = {rho}")));
        }
        let m2: f64 = (1..energy).map(|v| block.q[v][node].powi(2)).sum();
        let speed = m2.sqrt() / rho;
        let pressure = (gamma - 1.0) * (block.q[energy][node] - 0.5 * m2 / rho);
        out.push(match name {
            "speed" => speed,
            "pressure" => pressure,
            _ => {
                if pressure.is_nan() || pressure <= 0.0 {
                    return Err(undefined(
                        block,
                        node,
                        name,
                        format!("pressure p = {pressure}"),
                    ));
                }
                speed / (gamma * pressure / rho).sqrt()
            }
        });
    }
    Ok(out)
}

fn undefined(block: &SolutionBlock, node: usize, name: &str, why: String) -> Plot3dError {
    let [ni, nj, _] = block.dims;
    Plot3dError::Variable(format!(
        "{name} is undefined at node (i={}, j={}, k={}): {why}",
        node % ni,
        node / ni % nj,
        node / (ni * nj)
    ))
}
