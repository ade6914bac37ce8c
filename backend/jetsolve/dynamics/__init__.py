"""Fields that move: the Hamiltonian dynamics of free jet particles (thesis 3.6)."""
