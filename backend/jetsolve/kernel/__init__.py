"""The maths kernel: the matrix-valued Gaussian K_a and its derivatives, its truncation, sl_d.

``gaussian`` gives K_a (a = 1 divergence-free, a = 0 Gaussian) with its closed-form first
and second derivatives, ``third_derivative`` the third (for the particle dynamics),
``truncation`` the cut-off radius of a relative tolerance and the error bound it keeps, and
``basis`` the orthonormal basis of trace-free matrices in which 1-jets are solved.
"""
