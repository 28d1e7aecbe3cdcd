"""What the runs prove: certificates (Krawczyk in ball arithmetic), the verdict, cross-validation
of runs against certified roots, regression diffs, local dimension, golden results."""
