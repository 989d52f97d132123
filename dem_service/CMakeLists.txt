# filled in by the dem_service work
