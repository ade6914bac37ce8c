"""Request and response bodies of the API, one module per resource, named by role."""
